"""Writes coevo_demo.ipynb from coevo_demo.py (cells split at `# %%` lines; `# %% [markdown]`
cells have their leading `# ` removed). tests/python/test_demo.py checks the two agree.

    python3 examples/python/script_to_notebook.py
"""
import json
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))


def lines(text):
    parts = text.split("\n")
    return [p + "\n" for p in parts[:-1]] + [parts[-1]]


def main():
    src = open(os.path.join(HERE, "coevo_demo.py")).read()
    cells = []
    for k, chunk in enumerate(re.split(r"^# %%", src, flags=re.M)[1:]):
        head, _, body = chunk.partition("\n")
        body = body.strip("\n")
        if head.strip() == "[markdown]":
            text = "\n".join(l[2:] if l.startswith("# ") else l.lstrip("#") for l in body.split("\n"))
            cell = {"cell_type": "markdown", "metadata": {}, "source": lines(text)}
        else:
            cell = {"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                    "source": lines(body)}
        cell["id"] = "cell-%02d" % k
        cells.append(cell)
    nb = {"cells": cells,
          "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                       "language_info": {"name": "python"}},
          "nbformat": 4, "nbformat_minor": 5}
    with open(os.path.join(HERE, "coevo_demo.ipynb"), "w") as f:
        json.dump(nb, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
