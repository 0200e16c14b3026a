# tests for bake
