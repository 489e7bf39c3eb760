"""skyscatter: physically based atmospheric scattering, with numpy arrays in and out.

The same double-precision core as the ``skyscatter`` command, called directly::

    import skyscatter
    scene = skyscatter.Scene.preset("earth")
    scene.set_sun(elevation_deg=30.0)
    sky = skyscatter.render(scene, width=320, height=180)
    sky.radiance          # float32 (180, 320, 3), W m^-2 sr^-1 nm^-1 at sky.wavelengths_nm
    sky.save("sky.exr")   # the file `skyscatter render -o sky.exr` writes

Long calls (``render``, ``radiance``) release the GIL, use every core, report progress to a
callable ``progress(done, total)`` or a tqdm bar, and stop on Ctrl-C with KeyboardInterrupt.
Bad input raises ValueError with one line naming the field, the value and the valid range.
"""

import os as _os

# Mesa's Vulkan device-select layer asks Wayland for the display's GPU on every `gpu=True`
# call and, on a headless machine, prints "error: XDG_RUNTIME_DIR is invalid or not set" although
# nothing failed: skyscatter chooses its adapter itself. Switched off (Mesa's NODEVICE_SELECT)
# only in that case, as the command does, and here at import, before any render thread exists.
if (
    not (_os.environ.get("XDG_RUNTIME_DIR") and _os.path.isdir(_os.environ["XDG_RUNTIME_DIR"]))
    and "WAYLAND_DISPLAY" not in _os.environ
):
    _os.environ.setdefault("NODEVICE_SELECT", "1")

from ._skyscatter import (  # noqa: E402
    RenderResult,
    Scene,
    __version__,
    camera_rays,
    ephemeris,
    presets,
    radiance,
    render,
    spectral_wavelengths,
)

__all__ = [
    "RenderResult",
    "Scene",
    "__version__",
    "camera_rays",
    "ephemeris",
    "presets",
    "radiance",
    "render",
    "spectral_wavelengths",
]
