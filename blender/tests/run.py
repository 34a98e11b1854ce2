"""The add-on's tests, inside Blender (run by scripts/test.sh):

    blender -b --factory-startup --python-exit-code 1 --python blender/tests/run.py -- ZIP CLI [pytest args]

Installs ZIP (from scripts/build_blender_addon.sh) the way a user does, into a temporary user
scripts folder, enables it, and runs blender/tests with Debian's pytest (Blender runs on
Debian's Python 3.11, so its pytest is importable here). CLI is the quadzip tool, used to make
.qz files from the corpus and to decompress what Blender exports."""

import os
import sys
import tempfile

import bpy

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(args) < 2:
    print(__doc__)
    sys.exit(2)
zip_path, cli = os.path.abspath(args[0]), os.path.abspath(args[1])
scripts = tempfile.mkdtemp(prefix="qz-blender-")
os.environ["BLENDER_USER_SCRIPTS"] = scripts  # read when the add-on is installed, not at start-up
os.environ["QZ_CLI"] = cli
bpy.ops.preferences.addon_install(filepath=zip_path)
bpy.ops.preferences.addon_enable(module="io_mesh_qz")
assert hasattr(bpy.ops.import_mesh, "qz") and hasattr(bpy.ops.export_mesh, "qz"), "add-on did not register"

import pytest  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
code = pytest.main(["-p", "no:cacheprovider", "-q", here] + args[2:])
sys.exit(int(code))
