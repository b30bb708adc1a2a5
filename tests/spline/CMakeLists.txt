# tests of src/spline
