# SPDX-License-Identifier: MIT
"""Export glTF with Point Animation: the plugin's pa_export_gltf on the object's layer stack.

The export itself is the plugin's (docs/export.md): this module only finds the inputs. The
plugin writes the glTF file the mesh came from again with the stack as morph targets, so it
needs that file, and the mesh must still be the file's mesh: Blender's glTF importer keeps the
vertex order of a single-primitive mesh (tests/blender/test_replay_bake.py checks it), while
Blender's glTF exporter splits vertices at seams and sharp edges, so a file it writes does not
fit the layer (mapping its vertices back to the layer's is not done yet).
"""

import os

from . import abi, layers


def scene_fps(scene):
    return scene.render.fps / scene.render.fps_base


def export_gltf(context, obj, source_path, out_path, tolerance=-1.0):
    """Writes out_path from the glTF source_path and `obj`'s layer stack; returns the plugin's
    ExportReport and its notes. Raises LayerError for a missing source or a mesh that is not
    the source's, PluginError for the plugin's other refusals."""
    if not source_path:
        raise layers.LayerError(
            "Export glTF needs the .gltf/.glb the mesh was imported from (Source glTF)"
        )
    if not os.path.isfile(source_path):
        raise layers.LayerError(f"{source_path}: no such glTF file")
    state = layers.runtime(obj)
    try:
        return state.layer.export_gltf(source_path, out_path, scene_fps(context.scene), tolerance)
    except abi.PluginError as error:
        if error.status == 4:  # PA_ERROR_TOPOLOGY_MISMATCH
            raise layers.LayerError(
                f"{error}: the mesh '{obj.data.name}' is not the mesh of {source_path}; export "
                "needs the glTF file the mesh was imported from, unchanged"
            ) from None
        raise
