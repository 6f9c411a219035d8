"""Type stubs of lumo's native module (re-exported by ``lumo``)."""

import os
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float32]
EnvLike = Union[Array, str, "os.PathLike[str]"]
Progress = Callable[[int, int], object]

class LumoError(ValueError):
    """lumo's one-line error: the file or argument and what is wrong with it."""

class Bake:
    """A finished bake (see :func:`lumo.bake`)."""

    @property
    def specular(self) -> List[Array]:
        """Every mip as a (6, s, s, 3) array, faces +X, -X, +Y, -Y, +Z, -Z."""
    @property
    def roughness(self) -> List[float]:
        """The perceptual roughness each mip is filtered for."""
    @property
    def sh(self) -> Array:
        """SH9 irradiance coefficients, shape (9, 3)."""
    @property
    def dfg(self) -> Array:
        """The DFG table (n, n, 3): scale, bias, diffuse."""
    @property
    def lights(self) -> List[dict]:
        """Bright sources extracted as cap lights: direction, solid_angle, angular_radius_deg, radiance, irradiance."""
    @property
    def stages(self) -> List[Tuple[str, float]]:
        """Seconds per bake stage."""
    @property
    def target(self) -> str:
        """The target the bake is for ("lumo", "bevy", "gltf", "filament", "cesium")."""
    def write(self, path: Union[str, "os.PathLike[str]"], format: Optional[str] = None, faces: bool = False,
              name: Optional[str] = None) -> Union[str, List[str]]:
        """Write what `lumo bake` writes for the bake's target: lumo's bundle (returns the .ktx2
        path), or an engine target's files in the folder `path` under `name` (returns their paths)."""

def load_env(path: Union[str, "os.PathLike[str]"]) -> Array:
    """An .hdr/.exr (DWA included) or .ktx2 environment, or a built-in, as (H, W, 3)."""

def save(path: Union[str, "os.PathLike[str]"], array: Array, exposure: float = 0.0, tonemap: str = "pbr-neutral") -> None:
    """Write (H, W, 3) radiance as .exr/.hdr (linear) or .png (exposed, tone mapped, sRGB)."""

def sh9(env: EnvLike) -> Array:
    """SH9 irradiance coefficients of an environment, shape (9, 3)."""

def info(env: EnvLike) -> Dict[str, object]:
    """Size, luminance statistics, replaced texels, brightest direction and the sun."""

def bake(env: EnvLike, size: Optional[int] = None, samples: Optional[int] = None, brdf: str = "frostbite",
         target: str = "lumo", mips: Optional[int] = None, lut_size: Optional[int] = None,
         mapping: Optional[str] = None, device: str = "cpu", threads: Optional[int] = None,
         progress: Optional[Progress] = None, extract: Optional[bool] = None, format: Optional[str] = None,
         zstd: Optional[int] = None, irradiance_size: Optional[int] = None) -> Bake: ...

def render(scene: Optional[str] = None, env: Optional[EnvLike] = None, mode: str = "mc", spp: Optional[int] = None,
           width: Optional[int] = None, height: Optional[int] = None, seed: int = 0, device: str = "cpu",
           brdf: Optional[str] = None, bounces: int = 1, diffuse_spp: Optional[int] = None,
           specular_spp: Optional[int] = None, threads: Optional[int] = None, progress: Optional[Progress] = None,
           scene_toml: Optional[str] = None) -> Array: ...

def compare(test: Array, reference: Array, mask: Optional[npt.ArrayLike] = None) -> Dict[str, float]:
    """Relative RMSE, RMSE, per-value relative RMS, median relative error, mean bias, max |t - r|."""
