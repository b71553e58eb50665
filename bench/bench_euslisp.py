#!/usr/bin/env python3
"""Reading a EusLisp scene: the Python reader against irteusgl on the same file (room73b2 written out)."""
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from semantic_map_navigation.euslisp_compat.scene_dump import (dump_with_irteusgl, dump_with_python,  # noqa: E402
                                                                irteusgl_available)
from semantic_map_navigation.euslisp_compat.writer import write_euslisp_scene  # noqa: E402
from semantic_map_navigation.world import load_world  # noqa: E402


def best_of(function, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    world = load_world(ROOT / "worlds" / "room73b2.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "room73b2-scene.l"
        function = write_euslisp_scene(world, path)
        parts = sum(len(o.parts) for o in world.objects)
        python_s = best_of(lambda: dump_with_python(path, function), 5)
        print(f"scene: {len(world.objects)} objects, {parts} bodies, {len(world.spots)} spots")
        print(f"python reader:   {python_s * 1000:8.1f} ms")
        if irteusgl_available():
            eus_s = best_of(lambda: dump_with_irteusgl(path, function), 3)
            print(f"irteusgl reader: {eus_s * 1000:8.1f} ms (incl. starting irteusgl)")
            print(f"python / irteusgl time: {python_s / eus_s:.2f}")
        else:
            print("irteusgl reader: not installed (Debian package jskeus)")


if __name__ == "__main__":
    main()
