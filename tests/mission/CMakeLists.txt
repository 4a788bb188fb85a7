# tests of mission
