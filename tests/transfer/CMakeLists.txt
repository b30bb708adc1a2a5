# tests of src/transfer (and Layer::replace_keys, which it commits through), and the C ABI's
# pa_layer_transfer.
pa_add_test(pa_transfer_test SOURCES transfer_test.cpp
            LIBS pa_transfer pa_deformer pa_test_support TBB::tbb)
pa_add_test(pa_transfer_abi_test SOURCES transfer_abi_test.cpp
            LIBS pointanim_plugin pa_headers pa_test_support)

# The host's `transfer` command end to end (real plugin, sample arm, a PLY scene).
add_test(NAME TransferCli.SameMeshFarPartAndRefusals
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:pointanim_host> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/transfer_cli.cmake)
set_tests_properties(TransferCli.SameMeshFarPartAndRefusals PROPERTIES LABELS "host;e2e")
