# tests of src/mesh
pa_add_test(mesh_topology_test SOURCES topology_test.cpp LIBS pa_mesh)
pa_add_test(mesh_adjacency_test SOURCES adjacency_test.cpp LIBS pa_mesh pa_test_support)
pa_add_test(mesh_surface_test SOURCES surface_test.cpp LIBS pa_mesh pa_test_support TBB::tbb)
