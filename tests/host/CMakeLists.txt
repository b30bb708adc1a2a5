# tests of src/host
