# Renders Blender's Nishita sky texture as a 2048x1024 equirectangular EXR.
# Run: blender -b --factory-startup --python bench/blender_nishita_sky.py -- OUT.exr
# Cycles is used because it has an equirectangular camera (Eevee has none, and
# headless it falls back to slow software EGL).
import math
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
out = argv[0] if argv else "/tmp/blender_nishita_sky.exr"

scene = bpy.context.scene

# Empty scene: only the world shader contributes, so the render measures the sky.
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)

# World = Sky Texture (Nishita) -> Background. Air/dust/ozone stay at defaults (1.0).
world = bpy.data.worlds.new("NishitaWorld")
world.use_nodes = True
nodes = world.node_tree.nodes
sky = nodes.new("ShaderNodeTexSky")
sky.sky_type = "NISHITA"
sky.sun_elevation = math.radians(10.0)
sky.sun_rotation = 0.0
sky.altitude = 2.0
world.node_tree.links.new(sky.outputs["Color"], nodes["Background"].inputs["Color"])
scene.world = world

# Camera at the origin looking at the horizon: the horizon is the middle row and
# the sun (sun_rotation 0) lands in the middle column.
cam_data = bpy.data.cameras.new("Pano")
cam = bpy.data.objects.new("Pano", cam_data)
scene.collection.objects.link(cam)
cam.rotation_euler = (math.radians(90.0), 0.0, 0.0)
scene.camera = cam

r = scene.render
r.resolution_x, r.resolution_y, r.resolution_percentage = 2048, 1024, 100
r.film_transparent = False  # keep the world in the image
r.use_compositing = False   # no compositor pass needed
r.use_sequencer = False
r.image_settings.file_format = "OPEN_EXR"
r.image_settings.color_depth = "32"     # full float, like a physical renderer
r.image_settings.exr_codec = "NONE"     # skip compression cost
r.image_settings.color_mode = "RGB"

r.engine = "CYCLES"
cam_data.type = "PANO"
cam_data.cycles.panorama_type = "EQUIRECTANGULAR"  # Blender 3.4 API (moved in 4.x)
c = scene.cycles
c.device = "CPU"
c.samples = 1                  # sky is smooth; one camera ray per pixel suffices
c.use_adaptive_sampling = False
c.use_denoising = False
c.max_bounces = 0              # nothing to bounce off
c.use_auto_tile = False        # one tile for the whole image
c.filter_width = 0.01          # sample at pixel centres, no AA spread

r.filepath = out
bpy.ops.render.render(write_still=True)
print("WROTE", out)
