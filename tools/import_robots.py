#!/usr/bin/env python3
"""Copy URDFs from PyPI's `example-robot-data` 6.0.0 into tests/data/, with their licences.

Two sets:
- tests/data/dynamics/robots/: five robots with <visual>, <collision>, <gazebo> and
  <transmission> removed (mesh references are irrelevant to dynamics and urdf-rs never opens
  them), the files tools/pinocchio_fixtures.py computes reference dynamics for.
- tests/data/robots/erd-6.0.0/: every URDF of the package, byte for byte, at its path in the
  package (robots/<robot>_description/...), with each robot's LICENSE, README.md and other
  readme files beside it, the package licence and package.xml (which says which licence
  covers which robot) at the top, and a SOURCE.txt naming package, version and paths. No
  meshes: the URDFs name them but nothing here opens them. tests/it/robots.rs loads them all.

Run by hand in a throwaway venv, never a test-time dependency:
    python3 -m venv /tmp/erd && /tmp/erd/bin/pip install example-robot-data==6.0.0
    /tmp/erd/bin/python tools/import_robots.py
"""
import hashlib
import pathlib
import shutil
import sys
import xml.etree.ElementTree as ET

import cmeel  # noqa: F401  (installed with example-robot-data)

SHARE = pathlib.Path(sys.prefix) / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" \
    / "site-packages" / "cmeel.prefix" / "share" / "example-robot-data"
OUT = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "dynamics" / "robots"
VERSION = "6.0.0"
CORPUS = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "robots" / f"erd-{VERSION}"
# Licence and readme files copied beside each robot's URDFs (matched case-insensitively).
LICENCE_NAMES = ("license", "licence", "copying", "readme")

# (name, urdf path, licence files beside it)
ROBOTS = [
    ("panda", "robots/panda_description/urdf/panda.urdf",
     ["robots/panda_description/LICENSE", "robots/panda_description/README.md"]),
    ("ur5", "robots/ur_description/urdf/ur5_robot.urdf", ["robots/ur_description/README.md"]),
    ("solo12", "robots/solo_description/robots/solo12.urdf", ["robots/solo_description/README.md"]),
    ("anymal_c", "robots/anymal_c_simple_description/urdf/anymal.urdf",
     ["robots/anymal_c_simple_description/LICENSE", "robots/anymal_c_simple_description/README.md"]),
    ("talos_reduced", "robots/talos_data/robots/talos_reduced.urdf", ["robots/talos_data/README.md"]),
]

STRIP = {"visual", "collision", "gazebo", "transmission"}


def strip(elem):
    for child in list(elem):
        if child.tag in STRIP:
            elem.remove(child)
        else:
            strip(child)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for name, urdf, licences in ROBOTS:
        d = OUT / name
        d.mkdir(exist_ok=True)
        tree = ET.parse(SHARE / urdf)
        strip(tree.getroot())
        ET.indent(tree)
        tree.write(d / f"{name}.urdf", encoding="unicode", xml_declaration=True)
        for lic in licences:
            shutil.copy(SHARE / lic, d / pathlib.Path(lic).name)
        (d / "SOURCE.txt").write_text(
            f"From PyPI example-robot-data (package licence, see ../example-robot-data-LICENSE),\n"
            f"file {urdf}; <visual>, <collision>, <gazebo>, <transmission> removed by\n"
            f"tools/import_robots.py. Upstream and licence of the robot: README.md here.\n")
    # A 7-dof arm for the speed target: the Panda with its finger joints fixed (closed at 0).
    arm = ET.parse(OUT / "panda" / "panda.urdf")
    for joint in arm.getroot().iter("joint"):
        if joint.get("name", "").startswith("panda_finger_joint"):
            joint.set("type", "fixed")
            for tag in ("axis", "limit", "mimic", "dynamics"):
                for child in joint.findall(tag):
                    joint.remove(child)
    arm.write(OUT / "panda" / "panda_arm7.urdf", encoding="unicode", xml_declaration=True)
    dist = next((SHARE.parents[2]).glob("example_robot_data-*.dist-info"))
    shutil.copy(dist / "licenses" / "LICENSE", OUT / "example-robot-data-LICENSE")
    copy_corpus(dist)


def copy_corpus(dist):
    """Every URDF of the package, unmodified, with the licence files of its robot."""
    installed = dist.name.removeprefix("example_robot_data-").removesuffix(".dist-info")
    if installed != VERSION:
        sys.exit(f"example-robot-data {installed} is installed; this corpus is {VERSION}")
    if CORPUS.exists():
        shutil.rmtree(CORPUS)
    CORPUS.mkdir(parents=True)
    urdfs = sorted(p.relative_to(SHARE) for p in SHARE.rglob("*.urdf"))
    copied = []
    for rel in urdfs:
        (CORPUS / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(SHARE / rel, CORPUS / rel)
        copied.append(rel)
    robots = sorted({rel.parts[1] for rel in urdfs if rel.parts[0] == "robots"})
    licences = []
    for robot in robots:
        for p in sorted((SHARE / "robots" / robot).rglob("*")):
            if p.is_file() and p.name.lower().startswith(LICENCE_NAMES):
                rel = p.relative_to(SHARE)
                (CORPUS / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(p, CORPUS / rel)
                licences.append(rel)
    shutil.copyfile(dist / "licenses" / "LICENSE", CORPUS / "LICENSE")
    shutil.copyfile(SHARE / "package.xml", CORPUS / "package.xml")
    lines = [
        f"From PyPI example-robot-data {VERSION} (cmeel wheel), directory",
        "cmeel.prefix/share/example-robot-data/ of the installed package; copied byte for byte",
        "by tools/import_robots.py. Package licence: LICENSE (BSD-2-Clause); package.xml lists",
        "which licence covers which robot; each robot's LICENSE / README beside its URDFs.",
        "",
        f"{len(copied)} URDFs (sha256, path in the package = path here):",
    ]
    for rel in copied:
        digest = hashlib.sha256((SHARE / rel).read_bytes()).hexdigest()
        lines.append(f"{digest}  {rel.as_posix()}")
    lines += ["", "Licence and readme files:"] + [rel.as_posix() for rel in licences]
    (CORPUS / "SOURCE.txt").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
