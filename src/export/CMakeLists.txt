# pa::exporter: a layer stack as glTF morph targets (docs/export.md), linked into the plugin so
# that every host reaches it through pa_export_gltf.
add_library(pa_export STATIC morph_fit.cpp gltf_export.cpp)
target_link_libraries(pa_export PUBLIC pa_headers pa_deformer pa_io
                      PRIVATE pa_warnings pa_mesh TinyGLTF::TinyGLTF TBB::tbb)
