"""A bare install (`pip install torchrotor`, no extras), made from the full test environment:
on PYTHONPATH, this file is imported at interpreter start-up and makes every module of the
extras ([datasets], [distributed], [surrogate]) and of the test tools fail to import, as it
would where they are not installed.  Used by tests/test_first_contact.py.
"""

import sys

BLOCKED = (
    "pyarrow",
    "lightning",
    "lightning_fabric",
    "pytorch_lightning",
    "dask",
    "distributed",
    "jsonargparse",
    "pandas",
)


class _NotInstalled:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, _NotInstalled())
