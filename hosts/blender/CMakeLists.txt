# The Blender add-on as an installable zip (Edit > Preferences > Add-ons > Install...):
# pointanim/ holding the add-on's Python files and libpointanim.so beside them, which is the
# plugin path the add-on uses when its preference is empty. Built with the default target.
set(PA_BLENDER_ADDON_FILES
  __init__.py abi.py bake.py camera.py compat.py geometry.py gltf_export.py handlers.py layers.py
  operators.py onion.py pose.py prefs.py props.py rig.py sculpt.py session.py ui.py)
list(TRANSFORM PA_BLENDER_ADDON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/pointanim/)

set(PA_BLENDER_ADDON_ZIP ${PROJECT_BINARY_DIR}/pointanim_blender_addon.zip CACHE INTERNAL "")
set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
add_custom_command(
  OUTPUT ${PA_BLENDER_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/pointanim
  COMMAND ${CMAKE_COMMAND} -E copy ${PA_BLENDER_ADDON_FILES} ${stage}/pointanim/
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/docs/blender.md ${stage}/pointanim/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:pointanim_plugin> ${stage}/pointanim/libpointanim.so
  COMMAND ${CMAKE_COMMAND} -E rm -f ${PA_BLENDER_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E chdir ${stage}
          ${CMAKE_COMMAND} -E tar cf ${PA_BLENDER_ADDON_ZIP} --format=zip pointanim
  DEPENDS ${PA_BLENDER_ADDON_FILES} ${PROJECT_SOURCE_DIR}/docs/blender.md pointanim_plugin
  COMMENT "Packaging the Blender add-on with libpointanim.so"
  VERBATIM)
add_custom_target(pointanim_blender_addon ALL DEPENDS ${PA_BLENDER_ADDON_ZIP})
