# tests of src/deformer
