#!/usr/bin/env python3
"""Copy a handful of URDFs from PyPI's `example-robot-data` into tests/data/dynamics/robots/, with
their licences, stripping <visual>, <collision>, <gazebo> and <transmission> elements (mesh
references are irrelevant to dynamics and urdf-rs never opens them).

Run once by hand (pip install example-robot-data); never a test-time dependency.
"""
import pathlib
import shutil
import sys
import xml.etree.ElementTree as ET

import cmeel  # noqa: F401  (installed with example-robot-data)

SHARE = pathlib.Path(sys.prefix) / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" \
    / "site-packages" / "cmeel.prefix" / "share" / "example-robot-data"
OUT = pathlib.Path(__file__).resolve().parent.parent / "tests" / "data" / "dynamics" / "robots"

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


if __name__ == "__main__":
    main()
