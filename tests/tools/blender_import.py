# Imports a .glb with Blender's glTF importer and checks what relume's export promises:
#   blender -b --factory-startup --python tests/tools/blender_import.py -- FILE.glb
# a mesh with UVs and a material whose Principled BSDF takes image textures for base colour,
# metallic / roughness and normal (through a Normal Map node), each image with pixels.
# Prints one line per check and exits 0 when all pass, 1 otherwise (2: bad arguments).
import sys

import bpy
import numpy

# Debian 12's Blender 3.4 glTF importer still uses numpy.bool, which numpy 1.24 (Debian 12's)
# removed; the alias is what it meant.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def fail(problems):
    for p in problems:
        print("blender_import: FAIL " + p)
    sys.stdout.flush()
    sys.exit(1)


def upstream_image(socket, seen=None):
    """The image of an Image Texture node feeding `socket`, through any node in between
    (Separate RGB for metallic/roughness, Normal Map for normals)."""
    seen = seen or set()
    for link in socket.links:
        node = link.from_node
        if node.name in seen:
            continue
        seen.add(node.name)
        if node.type == "TEX_IMAGE" and node.image is not None:
            return node.image
        for inp in node.inputs:
            image = upstream_image(inp, seen)
            if image is not None:
                return image
    return None


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        print("usage: blender -b --python blender_import.py -- FILE.glb")
        sys.exit(2)
    path = argv[0]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        fail(["import_scene.gltf returned %s" % result])
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    problems = []
    if not meshes:
        fail(["no mesh object imported"])
    obj = meshes[0]
    mesh = obj.data
    print("blender_import: mesh %s: %d vertices, %d polygons, UV layers %s" %
          (obj.name, len(mesh.vertices), len(mesh.polygons), [uv.name for uv in mesh.uv_layers]))
    if len(mesh.polygons) == 0:
        problems.append("the mesh has no polygons")
    if len(mesh.uv_layers) == 0:
        problems.append("the mesh has no UV layer")
    if not mesh.materials or mesh.materials[0] is None or not mesh.materials[0].use_nodes:
        fail(problems + ["the mesh has no node material"])
    material = mesh.materials[0]
    bsdfs = [n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED"]
    if not bsdfs:
        fail(problems + ["material %s has no Principled BSDF" % material.name])
    bsdf = bsdfs[0]
    for socket in ("Base Color", "Metallic", "Roughness", "Normal"):
        image = upstream_image(bsdf.inputs[socket])
        if image is None:
            problems.append("Principled BSDF input %s has no image texture" % socket)
            continue
        width, height = image.size
        values = image.pixels[:]
        pixels = len(values)
        print("blender_import: %s <- image %s %dx%d, %d channels, %d values" %
              (socket, image.name, width, height, image.channels, pixels))
        if width == 0 or height == 0 or pixels == 0:
            problems.append("image %s for %s is empty" % (image.name, socket))
        elif max(values) <= 0.0:
            problems.append("image %s for %s is black" % (image.name, socket))
    if problems:
        fail(problems)
    print("blender_import: OK %s" % path)
    sys.stdout.flush()


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except Exception as e:  # any importer error must fail the run, not just print a trace
        fail(["%s: %s" % (type(e).__name__, e)])
