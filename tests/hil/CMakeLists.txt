# tests of hil
