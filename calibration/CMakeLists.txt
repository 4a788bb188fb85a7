# celestim_calibration: see docs/architecture.md
