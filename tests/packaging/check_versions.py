#!/usr/bin/python3
"""The version is the project's (CMakeLists.txt's project VERSION) everywhere else it is written: CITATION.cff
and the Python package (python/capsim/__init__.py, which python/pyproject.toml reads), so they cannot drift.

    check_versions.py SOURCE_DIR PROJECT_VERSION
"""
import os
import re
import sys

source, project_version = sys.argv[1], sys.argv[2]
found = {}
for path, pattern in (("CITATION.cff", r"^version:\s*\"?([^\s\"]+)\"?\s*$"),
                      ("python/capsim/__init__.py", r"^__version__\s*=\s*\"([^\"]+)\"")):
    with open(os.path.join(source, path)) as f:
        match = re.search(pattern, f.read(), re.MULTILINE)
    found[path] = match.group(1) if match else None
wrong = {path: version for path, version in found.items() if version != project_version}
for path, version in wrong.items():
    print(f"FAILED: {path} says version {version}, CMakeLists.txt's project VERSION is {project_version}")
if wrong:
    sys.exit(1)
print(f"passed: version {project_version} in CMakeLists.txt, " + " and ".join(found))
