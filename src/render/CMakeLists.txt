# pa_render: the reference host's pictures (camera framing, Embree ray casting, heat maps,
# sheets, trails, axes, PNG). Host-side only: the plugin never links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(pa_render STATIC image.cpp text.cpp png.cpp camera.cpp raycast.cpp shade.cpp
            heat.cpp layout.cpp trail.cpp axes.cpp)
target_link_libraries(pa_render PUBLIC pa_headers pa_camera PRIVATE pa_warnings pa_io pa_embree TBB::tbb
                      PkgConfig::STB)
