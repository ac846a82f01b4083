"""Execute a notebook headless with nbclient (as ./test does); fails on the first cell error.

    python python/run_notebook.py examples/python/quickstart.ipynb

The notebook runs in its own folder, on the kernel of this interpreter (ipykernel).
"""

import pathlib
import sys

import nbclient
import nbformat


def main(path: str) -> None:
    nb_path = pathlib.Path(path).resolve()
    nb = nbformat.read(nb_path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(nb_path.parent)}}
    )
    client.execute()
    cells = sum(1 for c in nb.cells if c.cell_type == "code")
    print(f"{nb_path.name}: {cells} code cells ran")


if __name__ == "__main__":
    main(sys.argv[1])
