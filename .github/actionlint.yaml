# actionlint's configuration. The actionlint that checks wheels.yml here (1.6.27) predates these
# GitHub-hosted runner labels; listing them keeps its unknown-label check for every other one.
self-hosted-runner:
  labels:
    - ubuntu-24.04
    - ubuntu-24.04-arm
    - macos-15-intel
