"""
The package's layers: every import points down, and rclpy stays in ``ros/``.

Read from the source with ``ast`` (function-level imports included), so a new import
that points up, or a ROS import outside ``ros/``, fails here with the line that made it.
"""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "occ_forecast_ros"

#: Layer of every top-level module and subpackage: a module may import its own layer's
#: modules and lower layers only (docs/architecture.md draws the same picture).
LAYERS = {
    "__init__": 0, "config": 0, "choices": 0, "errors": 0, "runtime": 0, "device": 0,
    "io": 1,
    "sensors": 2, "estimation": 2,
    "core": 3,
    "convert": 4, "evaluation": 4,
    "learning": 5, "sim": 5,
    "online": 6,
    "ros": 7,
    "commands": 8,
    "cli": 9,
}
ROS_PREFIXES = ("rclpy", "rosidl", "lifecycle_msgs", "tf2_ros", "tf2_msgs", "ament_index")


def _part(module: str) -> str:
    """Return the layer key of a dotted module name inside the package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def imports_of(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in a package file."""
    rel = path.relative_to(PACKAGE.parent).with_suffix("").parts
    module = ".".join(rel[:-1] if rel[-1] == "__init__" else rel)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if node.module is None:  # from . import a, b: each name may be a module
                found += [(node.lineno, f"{target}.{a.name}") for a in node.names]
            else:
                found.append((node.lineno, target))
    return found


def package_files() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_every_part_has_a_layer():
    parts = {p.stem if p.suffix == ".py" else p.name for p in PACKAGE.iterdir()
             if (p.suffix == ".py" or (p / "__init__.py").is_file())}
    assert parts == set(LAYERS), f"give each new module a layer: {sorted(parts ^ set(LAYERS))}"


def test_imports_point_down():
    upward = []
    for path in package_files():
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        here = _part(".".join(rel.parts))
        for line, target in imports_of(path):
            if target.split(".")[0] != PACKAGE.name:
                continue
            there = _part(target)
            if there != here and LAYERS[there] >= LAYERS[here] and not (
                    LAYERS[there] == LAYERS[here] == 0 and there != "__init__"):
                upward.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {target}")
    assert not upward, "imports against the layers:\n" + "\n".join(upward)


def test_ros_imports_only_in_ros():
    outside = [f"{path.relative_to(PACKAGE.parent)}:{line} imports {target}"
               for path in package_files() if "ros" not in path.relative_to(PACKAGE).parts[:1]
               for line, target in imports_of(path)
               if target.startswith(ROS_PREFIXES) or target.split(".")[0].endswith("_msgs")]
    assert not outside, "ROS imports outside ros/:\n" + "\n".join(outside)


def test_the_checker_sees_an_upward_import(tmp_path):
    """imports_of resolves relative imports as Python does (so the test above can fail)."""
    global PACKAGE
    fake = tmp_path / "occ_forecast_ros"
    (fake / "io").mkdir(parents=True)
    (fake / "io" / "__init__.py").write_text("")
    (fake / "io" / "bags.py").write_text("from ..online import forecaster\n"
                                         "from .frames import Frame\n")
    saved, PACKAGE = PACKAGE, fake
    try:
        found = imports_of(fake / "io" / "bags.py")
    finally:
        PACKAGE = saved
    assert found == [(1, "occ_forecast_ros.online"), (2, "occ_forecast_ros.io.frames")]
    assert LAYERS[_part(found[0][1])] > LAYERS["io"]


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(rel[:-1] if rel[-1] == "__init__" else rel)


def import_circles() -> list[list[str]]:
    """Every circle of imports (function-level ones included) among the package's modules."""
    modules = {_module_name(p): p for p in package_files()}
    graph = {}
    for name, path in modules.items():
        targets = set()
        for _, target in imports_of(path):
            while target and target not in modules:  # "pkg.mod.Name" -> "pkg.mod"
                target = target.rpartition(".")[0]
            if target and target != name and not name.startswith(target + "."):
                targets.add(target)
        graph[name] = targets
    circles, done = [], set()

    def walk(node: str, trail: list[str]) -> None:
        if node in trail:
            circles.append(trail[trail.index(node):] + [node])
            return
        if node in done:
            return
        for nxt in sorted(graph.get(node, ())):
            walk(nxt, trail + [node])
        done.add(node)

    for name in sorted(graph):
        walk(name, [])
    return circles


def test_no_import_circles():
    circles = import_circles()
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


def test_the_checker_sees_a_circle(tmp_path):
    """A lazy import back into a module that imports it is a circle too."""
    global PACKAGE
    fake = tmp_path / "occ_forecast_ros"
    (fake / "sim").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "sim" / "__init__.py").write_text("")
    (fake / "sim" / "world.py").write_text("from .scene import BLOCK\n")
    (fake / "sim" / "scene.py").write_text("def f():\n    from .world import World\n")
    saved, PACKAGE = PACKAGE, fake
    try:
        assert import_circles() == [["occ_forecast_ros.sim.scene", "occ_forecast_ros.sim.world",
                                     "occ_forecast_ros.sim.scene"]]
    finally:
        PACKAGE = saved
