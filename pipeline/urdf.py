"""The reference NAO V5.0 URDF without its meshes: the input of the independent cross-checks.

The pipeline builds its robot from its own tables (:mod:`pipeline.robot.model`) and
never reads the URDF. The cross-checks that model NAO independently of those tables —
the Pinocchio and MuJoCo tests, ``benchmarks/bench_robot.py`` and
``scripts/independent_replay.py`` — load ``../shared/reference/nao_v50.urdf`` through
:func:`stripped_urdf`: its meshes are not shipped, so every ``<visual>`` and
``<collision>`` element is dropped. Standard library only (the replay script stays
independent of the pipeline's stages).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

#: ``../shared/reference/nao_v50.urdf`` (beside the repository).
REFERENCE_URDF = Path(__file__).resolve().parents[2] / "shared" / "reference" / "nao_v50.urdf"


def stripped_urdf(src: str | Path = REFERENCE_URDF, *, mujoco: bool = False) -> ET.ElementTree:
    """Parse a URDF and drop its ``<visual>`` / ``<collision>`` elements.

    Parameters
    ----------
    src : str or Path
        The URDF (default :data:`REFERENCE_URDF`).
    mujoco : bool
        Also add MuJoCo's URDF compiler options as ``reference/nao.md`` loads it:
        ``discardvisual``, no ``fusestatic`` (static bodies kept), ``balanceinertia``.

    Returns
    -------
    xml.etree.ElementTree.ElementTree
    """
    tree = ET.parse(src)
    root = tree.getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    if mujoco:
        mj = ET.SubElement(root, "mujoco")
        ET.SubElement(mj, "compiler", discardvisual="true", fusestatic="false", balanceinertia="true")
    return tree


def write_stripped_urdf(dst: str | Path, src: str | Path = REFERENCE_URDF, *, mujoco: bool = False) -> Path:
    """Write :func:`stripped_urdf` of ``src`` to ``dst``; returns ``dst``."""
    stripped_urdf(src, mujoco=mujoco).write(dst)
    return Path(dst)
