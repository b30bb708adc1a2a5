# pa::transfer: a layer mapped onto a changed topology (Embree point queries on the old surface).
add_library(pa_transfer STATIC surface_query.cpp transfer_layer.cpp)
target_link_libraries(pa_transfer PUBLIC pa_headers pa_mesh pa_deformer
                      PRIVATE pa_warnings pa_embree TBB::tbb)
