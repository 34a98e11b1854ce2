# quadzip for Blender: File > Import / Export > quadzip (.qz). Quads stay quads, n-gons stay
# n-gons; UV maps, custom split normals, material slots, flat/smooth shading and vertex colours
# travel with them. The codec is the quadzip Python module, bundled beside this file by
# scripts/build_blender_addon.sh.
bl_info = {
    "name": "quadzip (.qz)",
    "author": "quadzip",
    "version": (1, 0, 0),
    "blender": (3, 4, 0),
    "location": "File > Import-Export > quadzip (.qz)",
    "description": "Import and export quadzip-compressed meshes with quads, n-gons, UVs, normals and materials kept",
    "category": "Import-Export",
}

if "bpy" in locals():  # Blender's "Reload Scripts" re-runs this file: reload the parts too
    import importlib

    for _name in ("axes", "import_qz", "export_qz"):
        if _name in locals():
            importlib.reload(locals()[_name])

import bpy
from bpy.props import BoolProperty, CollectionProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper, orientation_helper


def _codec_error(e):
    """What went wrong, for a report: the library's message for bad files, the OS's for I/O."""
    return str(e) if e.__class__.__name__ == "Error" else f"{e.__class__.__name__}: {e}"


@orientation_helper(axis_forward='-Z', axis_up='Y')
class ImportQZ(bpy.types.Operator, ImportHelper):
    """Load a quadzip (.qz) mesh: one object per file, polygons exactly as stored"""
    bl_idname = "import_mesh.qz"
    bl_label = "Import quadzip"
    bl_options = {'REGISTER', 'UNDO', 'PRESET'}

    filename_ext = ".qz"
    filter_glob: StringProperty(default="*.qz", options={'HIDDEN'})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement, options={'HIDDEN', 'SKIP_SAVE'})
    directory: StringProperty(subtype='DIR_PATH', options={'HIDDEN', 'SKIP_SAVE'})

    def execute(self, context):
        import os

        from . import axes, import_qz

        paths = [os.path.join(self.directory, f.name) for f in self.files if f.name] or [self.filepath]
        matrix = axes.signed_permutation(self.axis_forward, self.axis_up, importing=True)
        imported = 0
        for path in paths:
            try:
                imported += import_qz.load(context, path, matrix, self.report) is not None
            except Exception as e:  # a bad file is a report, never a traceback
                self.report({'ERROR'}, f"{os.path.basename(path)}: {_codec_error(e)}")
                return {'CANCELLED'}
        return {'FINISHED'} if imported else {'CANCELLED'}


@orientation_helper(axis_forward='-Z', axis_up='Y')
class ExportQZ(bpy.types.Operator, ExportHelper):
    """Save the selected mesh objects (or the active one) as one quadzip (.qz) mesh"""
    bl_idname = "export_mesh.qz"
    bl_label = "Export quadzip"
    bl_options = {'PRESET'}

    filename_ext = ".qz"
    filter_glob: StringProperty(default="*.qz", options={'HIDDEN'})

    use_selection: BoolProperty(name="Selection Only", default=True,
                                description="Export the selected mesh objects (else the active one only)")
    use_mesh_modifiers: BoolProperty(name="Apply Modifiers", default=False,
                                     description="Export the meshes as their modifiers leave them")
    use_world_space: BoolProperty(name="World Space", default=True,
                                  description="Apply the objects' transforms (positions stay bit for bit "
                                              "only where a transform is the identity)")
    use_uv: BoolProperty(name="UVs", default=True, description="Export the active UV map")
    use_normals: BoolProperty(name="Custom Normals", default=True,
                              description="Export custom split normals, where a mesh has them")
    use_colors: BoolProperty(name="Vertex Colors", default=True,
                             description="Export the active colour attribute, where it is per vertex")
    use_materials: BoolProperty(name="Materials and Shading", default=True,
                                description="Export each face's material name, flat or smooth shading "
                                            "and object name")
    position_bits: IntProperty(name="Position Bits", default=0, min=0, max=30,
                               description="Quantize positions to this many bits (0: lossless, bit for bit)")
    uv_bits: IntProperty(name="UV Bits", default=0, min=0, max=30,
                         description="Quantize texture coordinates (0: lossless)")
    normal_bits: IntProperty(name="Normal Bits", default=0, min=0, max=30,
                             description="Quantize normals, octahedral (0: lossless)")

    def execute(self, context):
        import os

        from . import axes, export_qz

        options = self.as_keywords(ignore=("axis_forward", "axis_up", "check_existing", "filter_glob", "filepath"))
        matrix = axes.signed_permutation(self.axis_forward, self.axis_up, importing=False)
        try:
            export_qz.save(context, self.filepath, matrix, self.report, **options)
        except Exception as e:
            self.report({'ERROR'}, f"{os.path.basename(self.filepath)}: {_codec_error(e)}")
            return {'CANCELLED'}
        return {'FINISHED'}


def menu_import(self, context):
    self.layout.operator(ImportQZ.bl_idname, text="quadzip (.qz)")


def menu_export(self, context):
    self.layout.operator(ExportQZ.bl_idname, text="quadzip (.qz)")


classes = (ImportQZ, ExportQZ)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
