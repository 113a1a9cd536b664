#!/usr/bin/env python3
"""Writes the small seed inputs in corpus/<target>/ (run from anywhere; overwrites seeds)."""
import hashlib, json, math, os, struct

HERE = os.path.dirname(os.path.abspath(__file__))
SEP = b"\n--relume-next-file--\n"


def seed(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


R = [[0.0621, 0.9969, 0.0478], [-0.1689, 0.0577, -0.9839], [-0.9837, 0.0530, 0.1720]]
cam = {"image_name": "IMG_0001.jpg", "width": 800, "height": 600, "fx": 1111.1, "fy": 1111.1,
       "cx": 400.0, "cy": 300.0, "k1": 0.01, "k2": 0.0, "k3": 0.0, "p1": 0.0, "p2": 0.0,
       "R": R, "t": [0.0, 0.01, 2.5]}
seed("cameras_json", "relume.json", json.dumps({"format": "relume-cameras", "cameras": [cam]}))
K = [[1111.1, 0, 400.0], [0, 1111.1, 300.0], [0, 0, 1]]
seed("cameras_json", "truth.json", json.dumps(
    {"width": 800, "height": 600, "K": K,
     "images": [{"name": "IMG_0001.jpg", "R": R, "t": [0, 0, 2.5]},
                {"name": "IMG_0002.jpg", "R": R, "t": [0.1, 0, 2.5]}]}))
seed("cameras_json", "eval.json", json.dumps(
    {"width": 64, "height": 48, "K": K, "views": [{"name": "view0", "R": R, "t": [0, 0, 3]}]}))

seed("colmap_text", "pinhole_radial", SEP.join([
    b"# Camera list\n1 PINHOLE 640 480 500 510 320.5 240.25\n2 SIMPLE_RADIAL 800 600 700 400 300 -0.05\n",
    b"# Image list\n9 0.7071067811865476 0 0 0.7071067811865476 1 2 3 1 b.jpg\n10 20 1 30 40 -1\n"
    b"7 2 0 0 0 0 0 0 2 a.jpg\n\n",
    b"7 1 2 3 4 5 6 0.25 9 0 7 1\n"]))
seed("colmap_text", "opencv", SEP.join([
    b"3 OPENCV 100 100 50 50 50 50 0.01 0.001 0.0001 0.0002\n"
    b"4 FULL_OPENCV 100 100 50 50 50 50 0.1 0 0 0 0 0 0 0\n",
    b"1 1 0 0 0 0 0 0 3 x.jpg\n\n2 1 0 0 0 1 1 1 4 y.jpg\n\n", b""]))


def le(fmt, *v):
    return struct.pack("<" + fmt, *v)


cams = le("Q", 2) + le("IiQQ", 7, 1, 640, 480) + le("4d", 500, 510, 320.5, 240.25)
cams += le("IiQQ", 9, 2, 800, 600) + le("4d", 700, 400, 300, -0.05)
h = math.sqrt(0.5)
imgs = le("Q", 2) + le("I", 3) + le("4d", h, 0, 0, h) + le("3d", 1, 2, 3) + le("I", 9) + b"b.jpg\0"
imgs += le("Q", 2) + le("ddq", 10, 20, 1) + le("ddq", 30, 40, -1)
imgs += le("I", 1) + le("4d", 2, 0, 0, 0) + le("3d", 0, 0, 0) + le("I", 7) + b"a.jpg\0" + le("Q", 0)
pts = le("Q", 1) + le("Q", 1) + le("3d", 0.5, -0.5, 4.0) + bytes([255, 128, 0]) + le("d", 0.7)
pts += le("Q", 2) + le("4I", 3, 0, 1, 5)
seed("colmap_binary", "pinhole_radial", SEP.join([cams, imgs, pts]))
opencv = le("Q", 1) + le("IiQQ", 4, 4, 100, 100) + le("8d", 50, 50, 50, 50, 0.01, 0, 0, 0)
one = le("Q", 1) + le("I", 1) + le("4d", 1, 0, 0, 0) + le("3d", 0, 0, 1) + le("I", 4) + b"x.jpg\0" + le("Q", 0)
seed("colmap_binary", "opencv_no_points", SEP.join([opencv, one, le("Q", 0)]))

xml = """<?xml version="1.0" encoding="UTF-8"?>
<document version="2.0.0">
  <chunk label="Chunk 1" enabled="true">
    <sensors next_id="1">
      <sensor id="0" label="Canon EOS 5DS R" type="frame">
        <resolution width="8688" height="5792"/>
        <calibration type="frame" class="adjusted">
          <resolution width="8688" height="5792"/>
          <f>5998.25</f><cx>5.33</cx><cy>-18.12</cy>
          <k1>-0.107</k1><k2>0.103</k2><k3>-0.0134</k3><p1>-0.000196</p1><p2>0.00046</p2>
        </calibration>
      </sensor>
    </sensors>
    <cameras next_id="3">
      <camera id="1" sensor_id="0" component_id="0" label="photo_1">
        <transform>0.789 -0.292 -0.540 -6.48 -0.244 -0.956 0.162 -0.217 -0.564 0.004 -0.826 0.201 0 0 0 1</transform>
      </camera>
      <camera id="2" sensor_id="0" component_id="0" label="photo_2"/>
    </cameras>
    <transform>
      <rotation locked="false">0 -1 0 1 0 0 0 0 1</rotation>
      <translation locked="false">-4.44 4.29 -0.38</translation>
      <scale locked="true">0.5</scale>
    </transform>
  </chunk>
</document>
"""
seed("metashape_xml", "two_cameras.xml", xml)
seed("metashape_xml", "components.xml", xml.replace(
    "<cameras", "<components next_id=\"1\" active_id=\"0\"><component id=\"0\"><transform>"
    "<rotation>1 0 0 0 1 0 0 0 1</rotation><translation>0 0 1</translation><scale>2</scale>"
    "</transform></component></components>\n    <cameras", 1))

with open(os.path.join(HERE, "..", "..", "data-samples", "lights.json")) as f:
    lights = json.load(f)
for light in lights["lights"]:
    if light["type"] == "environment":
        light["file"] = "env.exr"
seed("light_json", "relume.json", json.dumps(lights))
seed("light_json", "datasets.json", json.dumps({
    "key": {"type": "point", "position": [0.6, -0.6, 0.8], "intensity": 3.18},
    "flash": {"type": "flash"},
    "sky": {"type": "environment", "file": "env.exr", "strength": 0.5}}))

mesh = b"v 0 0 0\n"
entry = {"path": "mesh.obj", "role": "mesh", "bytes": len(mesh), "sha256": hashlib.sha256(mesh).hexdigest()}
roles = ["cameras", "flash_calibration", "texel_atlas", "ibr_samples", "diffuse_albedo",
         "specular_f0", "ggx_alpha", "normal", "fit_error", "confidence"]
manifest = {"format": "relume-bundle", "schema_version": 1, "created_by": "relume 0.1.0",
            "units": "metres", "up_axis": "Z", "atlas_resolution": 64, "photo_count": 2,
            "maps": {"diffuse_albedo": "maps/diffuse_albedo.exr"},
            "files": [entry] + [{"path": "maps/%s.exr" % r if r[0] in "dsgnfc" else r + ".bin",
                                 "role": r, "bytes": 10, "sha256": "0" * 64} for r in roles],
            "provenance": {}}
seed("bundle_manifest", "plausible.json", json.dumps(manifest))
hostile = dict(manifest, files=[entry, dict(entry, path="../secret.txt", role="cameras"),
                                dict(entry, path="/etc/passwd", role="flash_calibration"),
                                dict(entry, path="link.obj", role="texel_atlas"),
                                dict(entry, path="maps//x", bytes=-1)])
seed("bundle_manifest", "hostile.json", json.dumps(hostile))

# Regressions: inputs that once escaped as a non-relume exception or undefined behaviour.
seed("bundle_manifest", "regression_format_not_string.json", '{"format": 1}')
seed("bundle_manifest", "regression_huge_schema_version.json",
     '{"format": "relume-bundle", "schema_version": 4294967297, "files": []}')
seed("cameras_json", "regression_huge_width.json", json.dumps(
    {"format": "relume-cameras", "cameras": [dict(cam, width=1e300)]}))
seed("light_json", "regression_area_u_along_normal.json", json.dumps(
    {"lights": [{"name": "box", "type": "area", "center": [0, 0, 1], "normal": [0, 0, -1],
                 "u_axis": [0, 0, 2], "size_m": [0.3, 0.3], "radiance": 1.0}]}))
