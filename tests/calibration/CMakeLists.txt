# tests of calibration
