#!/usr/bin/env python3
"""docs/formats.md against real files: every dataset and root attribute a file holds must be in
the document's section for its format (tables whose first column names datasets/attributes in
backquotes, with <l>, <b>, <p> placeholders for layer, block and piece indices and {a,b} choices).
Usage: formats_doc.py DOC FILE...   (FILE: any dnf4d HDF5 file; `anim-info --json` lists it)"""
import json
import re
import subprocess
import sys

doc = open(sys.argv[1], encoding="utf-8").read()
sections = re.split(r"^(#{2,3} .*)$", doc, flags=re.M)
STANDARD = {"format", "format_version", "producer", "command", "config", "seed"}


def section_for(fmt):
    """The text of every section whose heading names the format, plus the general conventions."""
    text = ""
    for i in range(1, len(sections), 2):
        if f"`{fmt}`" in sections[i]:
            text += sections[i + 1]
            # A ### section belongs to its ## parent: add the parent's text (shared attributes).
            j = i - 2
            while j >= 1 and not sections[i].startswith("## ") and not sections[j].startswith("## "):
                j -= 2
            if j >= 1 and sections[i].startswith("### "):
                text += sections[j + 1].split("###")[0]
    return text


def patterns(text):
    """Regexes of the names in the first column of the section's tables and in `...` lists."""
    pats = []
    for name in re.findall(r"^\| `([^`]+)`", text, flags=re.M) + re.findall(r"`([a-z_]+(?:/[^`\s]+)?)`", text):
        for alt in name.split("`, `"):
            p = re.escape(alt)
            p = re.sub(r"\\?<[a-z]\\?>", "[0-9]+", p)
            p = re.sub(r"\\\{([^}]*)\\\}", lambda m: "(" + m.group(1).replace(",", "|").replace("\\", "") + ")", p)
            p = p.replace(r"\.\.\.", ".*")
            pats.append(re.compile("^" + p + "$"))
    return pats


problems = []
for path in sys.argv[2:]:
    info = json.loads(subprocess.run(["anim-info", "--json", path], check=True, capture_output=True, text=True).stdout)
    fmt = info.get("format", "")
    text = section_for(fmt)
    if not text:
        problems.append(f"{path}: format {fmt} has no section in {sys.argv[1]}")
        continue
    pats = patterns(text)
    for ds in info.get("datasets", {}):
        if not any(p.match(ds) for p in pats):
            problems.append(f"{path} ({fmt}): dataset {ds} is not documented")
    for attr in info.get("root_attributes_all", info.get("root_attributes", {})):
        if attr not in STANDARD and not any(p.match(attr) for p in pats):
            problems.append(f"{path} ({fmt}): attribute {attr} is not documented")

for p in problems:
    print(p)
sys.exit(1 if problems else 0)
