# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""The README's Python example runs as written, and `cmake --install` gives a package that
imports and renders from any folder."""
import os
import pathlib
import re
import subprocess
import sys

SOURCE_DIR = pathlib.Path(os.environ.get("CELESTIM_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BUILD_DIR = pathlib.Path(os.environ.get("CELESTIM_BUILD_DIR", SOURCE_DIR / "build"))


def readme_example():
    text = (SOURCE_DIR / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no ```python block"
    return blocks[0]


def test_the_readme_example_prints_the_demo_stats(tmp_path):
    code = readme_example()
    assert len(code.strip().splitlines()) <= 10
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                            text=True, timeout=300, env=os.environ)
    assert result.returncode == 0, result.stderr
    assert "hit_pixels" in result.stdout
    hit = int(re.search(r"'hit_pixels': (\d+)", result.stdout).group(1))
    assert hit > 100000  # the 1 km demo body fills a good part of the 1024² frame


def test_an_installed_package_imports_from_anywhere(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BUILD_DIR), "--prefix", str(prefix), "--component",
                    "python"], check=True, capture_output=True, timeout=300)
    site = next(prefix.glob("lib/python3*/dist-packages"))
    assert (site / "celestim" / "__init__.pyi").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    probe = ("import celestim, celestim.spice; "
             "print(celestim.__file__); "
             "job = celestim.load_job({'camera': {'resolution_px': [32, 32], 'fov_deg': 40}}, "
             "{'samples': [{'camera': {'position_m': [0, 0, -5], 'orientation': [1, 0, 0, 0]}, "
             "'bodies': [{'position_m': [0, 0, 0], 'orientation': [1, 0, 0, 0]}], "
             "'sun': {'direction': [0, 0, -1]}}]}, "
             "[{'shape': {'sphere': {'radius_m': 1}}, 'material': {'model': 'lambert', 'albedo': 0.3}}]); "
             "print(celestim.Renderer(job).render(0).stats['hit_pixels'])")
    result = subprocess.run([sys.executable, "-c", probe], cwd=elsewhere, env=env,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.split()
    assert lines[0].startswith(str(site))
    assert int(lines[1]) > 50


def stub_names(path):
    return set(re.findall(r"^(?:def|class) (\w+)", path.read_text(), flags=re.M))


def test_the_stubs_name_every_public_function_and_class():
    import celestim

    package = pathlib.Path(celestim.__file__).parent
    public = {n for n in dir(celestim) if not n.startswith("_") and callable(getattr(celestim, n))}
    assert public == stub_names(package / "__init__.pyi")
    spice_public = {n for n in dir(celestim.spice) if not n.startswith("_")}
    assert spice_public == stub_names(package / "spice.pyi")
    # And every one has a docstring.
    for name in public:
        assert getattr(celestim, name).__doc__, name
