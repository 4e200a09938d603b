"""A user's robot model file made ready for Drake's Parser: the file type, ``package://`` paths,
and the quirks vendor files have, each repaired and reported as a warning naming its link/line.

Drake's :class:`~pydrake.multibody.parsing.Parser` reads URDF, SDF and MJCF (``.xml``); this
module does not parse robots itself. It finds the packages (every ``package.xml`` beside the file
or in a folder above it, plus ``NAME=DIR`` pairs given by the user), and for a URDF it reads the
XML tree to repair what makes Drake refuse a vendor file:

* a ``<material>`` referenced by name but never defined: defined as grey (Drake refuses the file);
* an ``<inertia>`` that fails Drake's physical-validity test
  (``RotationalInertia.CouldBePhysicallyValid``): its principal moments are made valid, negative
  ones set to 0, then the two smaller raised by equal amounts until they sum to the largest (the
  principal axes kept), the least change that satisfies the triangle inequality;
* a link without ``<inertial>``: reported (Drake makes it massless);
* a collision mesh Drake cannot read for collision (only ``.obj``, ``.vtk``, ``.gltf``): the
  ``<collision>`` is dropped (the link keeps its visuals) and reported.

A mesh file that does not exist, an unknown package, or a file Drake's Parser cannot read is a
:class:`ModelImportError` naming the file (exit 2 on the command line). Every mesh filename of a
URDF is made an absolute ``file://`` URL, so the repaired text parses from a string.
"""

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

import numpy as np
from pydrake.multibody.tree import RotationalInertia

from drake_tail.drake.plant import PACKAGE_NAME, urdf_directory
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.model_source import MODEL_FORMATS, ModelSource

__all__ = ["ModelImportError", "COLLISION_MESH_FORMATS", "GREY", "MAX_MODEL_BYTES", "find_packages",
           "model_file",
           "parse_package_paths", "prepare_model", "prepare_robot_model", "repair_inertia"]

#: Mesh formats Drake reads for collision geometry.
COLLISION_MESH_FORMATS = (".obj", ".vtk", ".gltf")
#: The colour [rgba] given to a material that is referenced but never defined.
GREY = "0.5 0.5 0.5 1"
#: The largest model file read [bytes]: a robot's URDF, SDF or MJCF text (its meshes are files
#: of their own); the largest published legged-robot descriptions are well under 1 MB.
MAX_MODEL_BYTES = 32 * 1024 * 1024


class ModelImportError(DrakeTailError):
    """The model file cannot be used: missing, unreadable, an unknown type, a missing mesh or
    package (``field`` is ``"model"``, or ``"package_path"`` for a bad ``NAME=DIR``)."""


def model_file(path) -> Path:
    """The model file ``path`` names: a path, or a ``package://drake_tail/...`` URL of the
    package's own models (``package://drake_tail/quadruped.urdf``).

    Raises:
        ModelImportError: a ``package://`` URL of another package.
    """
    text = str(path)
    prefix = f"package://{PACKAGE_NAME}/"
    if text.startswith(prefix):
        return urdf_directory() / text[len(prefix):]
    if text.startswith("package://"):
        raise ModelImportError(f"{text}: only package://{PACKAGE_NAME}/ model URLs are known; "
                               "give the file's path", field="model")
    return Path(text)


def parse_package_paths(pairs) -> dict:
    """``{name: directory}`` from ``"NAME=DIR"`` strings (``--package-path``).

    Raises:
        ModelImportError: a pair without ``=`` or a directory that does not exist.
    """
    out = {}
    for pair in pairs or ():
        name, sep, folder = str(pair).partition("=")
        if not sep or not name or not folder:
            raise ModelImportError(f"package_path: {pair!r} is not NAME=DIR", field="package_path")
        if not Path(folder).is_dir():
            raise ModelImportError(f"package_path: {folder!r} (package {name!r}) is not a "
                                   "directory", field="package_path")
        out[name] = str(Path(folder).resolve())
    return out


def find_packages(model_file, package_paths: "dict | None" = None) -> tuple:
    """``(name, directory)`` of each package: the ``package.xml`` files beside ``model_file`` and
    in every folder above it (nearest first), then ``package_paths`` (which win on a name)."""
    found = {}
    for folder in Path(model_file).resolve().parents:
        xml = folder / "package.xml"
        if xml.is_file():
            try:
                name = ET.parse(xml).getroot().findtext("name")
            except (OSError, ET.ParseError):
                continue
            if name and name.strip() not in found:
                found[name.strip()] = str(folder)
    found.update(package_paths or {})
    return tuple(found.items())


def repair_inertia(matrix) -> "np.ndarray | None":
    """The valid rotational inertia nearest ``matrix`` by the rule of the module docstring, or
    ``None`` when ``matrix`` already passes Drake's test."""
    m = np.asarray(matrix, dtype=float)
    inertia = RotationalInertia(m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2])
    if inertia.CouldBePhysicallyValid():
        return None
    moments, axes = np.linalg.eigh((m + m.T) / 2)
    moments = np.maximum(moments, 0.0)  # ascending
    excess = moments[2] - moments[0] - moments[1]
    if excess > 0:
        moments[:2] += excess / 2
    return axes @ np.diag(moments) @ axes.T


def _lines(text: str) -> list:
    """The line of each element's start tag, in document order (ElementTree keeps none)."""
    lines = []
    parser = expat.ParserCreate()
    parser.StartElementHandler = lambda name, attrs: lines.append(parser.CurrentLineNumber)
    parser.Parse(text, True)
    return lines


def _resolve_mesh(filename: str, model_dir: Path, packages: dict, model_file: str) -> Path:
    if filename.startswith("package://"):
        name, _, rest = filename[len("package://"):].partition("/")
        if name not in packages:
            raise ModelImportError(
                f"{model_file}: mesh {filename}: unknown package {name!r} (no package.xml "
                f"naming it beside or above the model; give --package-path {name}=DIR)",
                field="model")
        path = Path(packages[name]) / rest
    elif filename.startswith("file://"):
        path = Path(filename[len("file://"):])
    else:
        path = model_dir / filename
    if not path.is_file():
        raise ModelImportError(f"{model_file}: mesh file {path} ({filename}) does not exist",
                               field="model")
    return path.resolve()


def _fmt(value: float) -> str:
    return repr(float(value))


def _repair_urdf(path: Path, packages: dict) -> tuple:
    """The repaired URDF text of ``path`` and the warnings (see the module docstring)."""
    try:
        text = path.read_text()
        root = ET.fromstring(text)
        lines = _lines(text)
    except (OSError, UnicodeDecodeError, ET.ParseError, expat.ExpatError) as err:
        raise ModelImportError(f"{path}: not a readable URDF: {err}", field="model") from None
    if root.tag != "robot":
        raise ModelImportError(f"{path}: not a URDF (the root element is <{root.tag}>, not "
                               "<robot>)", field="model")
    line = dict(zip(root.iter(), lines))
    warnings = []
    defined = {m.get("name") for m in root.findall("material")
               if m.find("color") is not None or m.find("texture") is not None}
    for link in root.findall("link"):
        name = link.get("name")
        for visual in link.findall("visual"):
            material = visual.find("material")
            if material is not None and material.get("name"):
                defined_here = (material.find("color") is not None
                                or material.find("texture") is not None)
                if defined_here:
                    defined.add(material.get("name"))
    added = set()
    for link in root.findall("link"):
        name = link.get("name")
        for visual in link.findall("visual"):
            material = visual.find("material")
            if material is None or not material.get("name"):
                continue
            if material.find("color") is not None or material.find("texture") is not None:
                continue
            key = material.get("name")
            if key not in defined and key not in added:
                top = ET.Element("material", name=key)
                ET.SubElement(top, "color", rgba=GREY)
                root.insert(0, top)
                added.add(key)
                warnings.append(f"{path.name}:{line[material]}: link {name!r}: material "
                                f"{key!r} is used but never defined; coloured grey")
        inertial = link.find("inertial")
        if inertial is None:
            if name != "world":
                warnings.append(f"{path.name}:{line[link]}: link {name!r} has no <inertial>; "
                                "Drake makes it massless")
        else:
            element = inertial.find("inertia")
            if element is not None:
                get = {k: float(element.get(k, 0.0)) for k in
                       ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
                if not all(math.isfinite(v) for v in get.values()):
                    raise ModelImportError(f"{path}:{line[element]}: link {name!r}: the inertia "
                                           "has a non-finite entry", field="model")
                matrix = np.array([[get["ixx"], get["ixy"], get["ixz"]],
                                   [get["ixy"], get["iyy"], get["iyz"]],
                                   [get["ixz"], get["iyz"], get["izz"]]])
                fixed = repair_inertia(matrix)
                if fixed is not None:
                    for key, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                                        ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
                        element.set(key, _fmt(fixed[i, j]))
                    before = np.linalg.eigvalsh((matrix + matrix.T) / 2)
                    after = np.linalg.eigvalsh(fixed)
                    warnings.append(
                        f"{path.name}:{line[element]}: link {name!r}: the inertia fails Drake's "
                        f"physical-validity test (principal moments "
                        f"{', '.join(f'{v:.6g}' for v in before)} kg m^2 violate the triangle "
                        f"inequality); replaced by principal moments "
                        f"{', '.join(f'{v:.6g}' for v in after)} kg m^2")
        for collision in link.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            suffix = Path(mesh.get("filename", "")).suffix.lower()
            if suffix not in COLLISION_MESH_FORMATS:
                link.remove(collision)
                warnings.append(f"{path.name}:{line[mesh]}: link {name!r}: collision mesh "
                                f"{mesh.get('filename')} is a {suffix or 'suffix-less'} file "
                                "Drake cannot use for collision; collision dropped (visual only)")
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename")
        if not filename:
            raise ModelImportError(f"{path}:{line[mesh]}: a <mesh> without a filename",
                                   field="model")
        # file:// (Drake refuses a bare path in a model parsed from a string)
        mesh.set("filename", _resolve_mesh(filename, path.parent, packages, str(path)).as_uri())
    return ET.tostring(root, encoding="unicode"), warnings


def prepare_model(model_file, *, package_paths: "dict | None" = None) -> ModelSource:
    """The :class:`~drake_tail.model.model_source.ModelSource` of ``model_file``.

    Args:
        model_file: a ``.urdf``, ``.sdf`` or MJCF ``.xml`` file.
        package_paths: extra packages, name -> directory (``--package-path NAME=DIR``).

    Raises:
        ModelImportError: the file is missing, not a regular file, larger than
            :data:`MAX_MODEL_BYTES`, of another type, not readable XML, or a mesh or package it
            names is missing (the message names the file).
    """
    path = Path(model_file)
    if not path.is_file():
        what = "does not exist"
        if path.is_dir():
            what = "is a directory, not a model file"
        elif path.is_fifo() or path.is_char_device() or path.is_block_device() or \
                path.is_socket():
            what = (f"is a {'FIFO' if path.is_fifo() else 'device or socket'}; accepted: a "
                    "regular file")
        raise ModelImportError(f"{path}: the model file {what}", field="model")
    path = path.resolve()
    size = path.stat().st_size
    if size > MAX_MODEL_BYTES:
        raise ModelImportError(f"{path}: the model file has {size} bytes; accepted at most "
                               f"{MAX_MODEL_BYTES} bytes (a robot description; meshes are files "
                               "of their own)", field="model")
    fmt = MODEL_FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise ModelImportError(f"{path}: unknown model type {path.suffix!r}; accepted: "
                               f"{', '.join(MODEL_FORMATS)} (URDF, SDF, MJCF)", field="model")
    packages = find_packages(path, package_paths)
    if fmt != "urdf":
        return ModelSource(filename=str(path), format=fmt, packages=packages)
    text, warnings = _repair_urdf(path, dict(packages))
    return ModelSource(filename=str(path), format=fmt, text=text, packages=packages,
                       warnings=tuple(warnings))



def prepare_robot_model(model) -> ModelSource:
    """:func:`prepare_model` of a robot file's ``model:`` section (a
    :class:`~drake_tail.model.robot_3d.ModelSpec`), its errors naming the key ``model.path``."""
    try:
        return prepare_model(model_file(model.path), package_paths=dict(model.package_paths))
    except ModelImportError as err:
        raise ModelImportError(f"model.path: {err}", field="model.path") from None
