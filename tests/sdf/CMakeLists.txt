# tests for sdf
