//! What a sweep block reduces to, computed in bulk: per-segment metric summaries (exact sums,
//! log-bucket histograms) and the ε-dominance archive of a set of curves.
//!
//! The Python reducers (opah.engine.reducers) define the values; these functions compute the
//! same bits faster, and the tests there compare them with numpy references.

pub mod archive;
mod box_sweep;
pub mod summary;

pub use archive::{epsilon_archive, ArchiveInput};
pub use summary::{batch_segment_stats, fsum, segment_stats, Stats, HIST_SUB};
