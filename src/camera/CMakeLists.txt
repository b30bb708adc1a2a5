# pa::camera: the click-session camera (perspective and orthographic), its one validation rule,
# its rays and their inverse; used by the picker, the renderer, the session parser and the bench.
add_library(pa_camera STATIC camera.cpp)
target_link_libraries(pa_camera PUBLIC pa_headers PRIVATE pa_warnings)
