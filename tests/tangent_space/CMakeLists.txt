# tests of src/tangent_space
