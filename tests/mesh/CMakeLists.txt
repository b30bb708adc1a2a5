# tests of src/mesh
