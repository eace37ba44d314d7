#!/usr/bin/env python3
"""The documentation holds together: every link in README.md and docs/*.md names a file of this
repository that exists (no link leaves it), and the scenarios the README shows are the files in
deploy/scenarios/, byte for byte. Run: python3 tests/tools/docs_test.py [REPO_ROOT]."""
import os
import re
import sys
import unittest

ROOT = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def documents():
    docs = [os.path.join(ROOT, "README.md")]
    docs += sorted(os.path.join(ROOT, "docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md"))
    return docs


class Docs(unittest.TestCase):
    def test_every_link_names_a_file_of_the_repository(self):
        links = 0
        for doc in documents():
            text = read(doc)
            for target in LINK.findall(text):
                links += 1
                where = os.path.relpath(doc, ROOT)
                self.assertNotRegex(target, r"^[a-z]+:", f"{where}: {target} leaves the repository")
                path = os.path.normpath(os.path.join(os.path.dirname(doc), target.split("#")[0]))
                self.assertTrue(path.startswith(ROOT + os.sep), f"{where}: {target} points outside the repository")
                self.assertTrue(os.path.exists(path), f"{where}: {target}: no such file")
        self.assertGreater(links, 20)

    def test_every_doc_is_reachable_from_the_readme(self):
        readme = read(os.path.join(ROOT, "README.md"))
        for doc in documents()[1:]:
            name = "docs/" + os.path.basename(doc)
            self.assertIn("](" + name + ")", readme, f"the README does not link {name}")

    def test_the_readmes_scenarios_are_the_shipped_files(self):
        readme = read(os.path.join(ROOT, "README.md"))
        blocks = re.findall(r"```yaml\n(.*?)```", readme, re.S)
        shown = 0
        for block in blocks:
            name = re.search(r"^name: (\S+)$", block, re.M)
            self.assertIsNotNone(name, "a YAML block of the README without a name: key")
            path = os.path.join(ROOT, "deploy", "scenarios", name.group(1) + ".yaml")
            self.assertTrue(os.path.exists(path), f"the README shows {name.group(1)}, which is not in deploy/scenarios")
            self.assertEqual(block, read(path), f"the README's {name.group(1)} differs from {path}")
            shown += 1
        self.assertGreaterEqual(shown, 2)


if __name__ == "__main__":
    unittest.main()
