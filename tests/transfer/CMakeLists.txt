# tests of src/transfer (and Layer::replace_keys, which it commits through), and the C ABI's
# pa_layer_transfer.
pa_add_test(pa_transfer_test SOURCES transfer_test.cpp
            LIBS pa_transfer pa_deformer pa_test_support TBB::tbb)
pa_add_test(pa_transfer_abi_test SOURCES transfer_abi_test.cpp
            LIBS pointanim_plugin pa_headers pa_test_support)
