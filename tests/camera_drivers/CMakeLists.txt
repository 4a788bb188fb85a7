# tests of camera_drivers
