# tests of src/armature_picker
