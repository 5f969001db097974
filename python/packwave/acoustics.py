"""Pulses through a packing: the laboratory's measurement in the dynamics."""

from __future__ import annotations

from typing import Any, Dict, Optional

from . import _core
from ._arguments import ConfigLike, PathLike, Progress, _choice, _declared, _dir, _integer, _positive, _progress
from ._core import State
from .configuration import _with


def pulse(
    state: State,
    axis: str = "z",
    wave: str = "P",
    copies: Optional[int] = None,
    wavelength: Optional[float] = None,
    signal: Optional[str] = None,
    amplitude: Optional[float] = None,
    damping: Optional[float] = None,
    receivers: Optional[int] = None,
    duration: Optional[float] = None,
    sample: Optional[str] = None,
    frequency: Optional[float] = None,
    single: bool = False,
    allow_unrelaxed: bool = False,
    config: ConfigLike = None,
    progress: Progress = None,
    output: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """A pulse through ``state`` and its time of flight (``packwave pulse``, docs/physics.md section 11).

    Returns the CLI's ``pulse.json`` as a dict (``velocity_first_arrival``,
    ``velocity_peak``, ``velocity_xcorr``, ``velocity_stiffness`` [m/s],
    ``sliding_fraction`` and ``velocity_stiffness_sliding`` (the speed with the
    contacts at the Coulomb bound given no K_T: the lower bound), ``dispersion``, ``attenuation``, ``band_gap``, ``energy``, ``warnings``,
    ...) with ``time`` [s], ``signals`` [m/s] (receivers x samples: each
    receiver's mean velocity along the polarisation) and ``stresses`` [Pa]
    (its stress sigma_ne, positive in compression) as arrays. ``wavelength`` (diameters), ``signal``, ``amplitude`` (peak strain)
    and ``receivers`` override ``pulse.*`` of the configuration; ``state`` is
    not changed (the pulse runs on copies). A state not in equilibrium is
    refused unless ``allow_unrelaxed``. ``output``: a directory that receives
    ``pulse.json``, ``signals.csv`` and ``stresses.csv``, as the CLI's.

    A laboratory sample (``packwave.laboratory``'s states, with a top piston
    and a floor) takes the pulse between its pistons (``sample`` "auto", or
    "pistons"; "periodic" the replicated sample; docs/physics.md section 12):
    ``frequency`` [Hz] (default ``pulse.piston_frequency``, the laboratory's
    500 kHz; ``wavelength`` alone sets it from the affine speed), the times of
    flight piston to piston (``velocity_first_break``, ``velocity_peak``,
    ``velocity_xcorr``, ``piston_to_piston``), ``signals`` the receivers'
    slabs and ``pistons`` (2 x samples: the piston's velocity [m/s], the
    floor's stress [Pa]); ``output`` receives ``pistons.csv`` instead of
    ``stresses.csv``.
    """
    _choice("axis", axis, ("x", "y", "z"))
    _choice("wave", wave, _core.enum_names("wave"))
    keys: Dict[str, Any] = {}
    scale = (
        None if wavelength is None else float(_declared("wavelength", wavelength, "pulse.wavelength")),
        None if frequency is None else float(_declared("frequency", frequency, "pulse.piston_frequency")),
    )
    if signal is not None:
        keys["signal"] = _choice("signal", signal, _core.enum_names("source signal"))
    if amplitude is not None:
        keys["amplitude"] = float(_declared("amplitude", amplitude, "pulse.amplitude"))
    if receivers is not None:
        keys["receivers"] = int(_declared("receivers", receivers, "pulse.receivers"))
    if sample is not None:
        keys["sample"] = _choice("sample", sample, _core.enum_names("pulse sample"))
    cfg = _with(config, {"pulse": keys})
    p = _core.PulseParams(cfg)
    p.set_scale(*scale)
    p.axis = "xyz".index(axis)
    p.wave = wave
    if copies is not None:
        p.copies = _integer("copies", copies, 1, 1000)
    if damping is not None:
        p.damping_ratio = float(_declared("damping", damping, "contact.damping_ratio"))
    if duration is not None:
        p.duration = _positive("duration", duration, "s")
    p.inverted_pair = not single and p.inverted_pair
    cb, bar = _progress(progress, None, "run")
    try:
        return _core.pulse(state, p, bool(allow_unrelaxed), cfg, cb, _dir(output))
    finally:
        if bar is not None:
            bar.close()
