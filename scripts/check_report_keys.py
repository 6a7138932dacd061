#!/usr/bin/env python3
"""Lists the keys of a JSON report that no document names.

Usage: scripts/check_report_keys.py REPORT.json DOC.md [DOC.md ...]

Every key of the report, at any depth (array elements are walked, their index left out), is
written as a dotted path: `coverage.regions.area_outside`. A document names a key when one of
its `code spans` holds a dotted path that equals the key's path or its last segments
(`area_outside`, `regions.area_outside`); a segment written `<name>` or `*` stands for any one
segment (`bodies.<body>` names every key under `bodies`). Exit 0 when every key is named, 1 when
some are not (each printed on stdout), 2 on bad usage.
"""
import json
import re
import sys


def key_paths(value, prefix=()):
    if isinstance(value, dict):
        for k, v in value.items():
            path = prefix + (k,)
            yield path
            yield from key_paths(v, path)
    elif isinstance(value, list):
        for v in value:
            yield from key_paths(v, prefix)


def doc_patterns(text):
    patterns = set()
    for span in re.findall(r'`([^`\n]+)`', text):
        for token in re.findall(r'[A-Za-z0-9_<>*|\[\].-]+', span):
            segs = tuple(s for s in token.replace('[]', '').split('.') if s)
            if any(not is_wild(s) for s in segs):
                patterns.add(segs)
    return patterns


def is_wild(seg):
    return seg == '*' or (seg.startswith('<') and seg.endswith('>'))


def named(path, patterns):
    for pat in patterns:
        n = len(pat)
        if n <= len(path) and all(is_wild(p) or p == s for p, s in zip(pat, path[len(path) - n:])):
            return True
    return False


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    try:
        with open(argv[1]) as f:
            report = json.load(f)
        text = ''
        for doc in argv[2:]:
            with open(doc) as f:
                text += f.read() + '\n'
    except (OSError, ValueError) as e:
        print('check_report_keys.py: error: %s' % e, file=sys.stderr)
        return 2
    patterns = doc_patterns(text)
    missing = sorted({'.'.join(p) for p in key_paths(report) if not named(p, patterns)})
    for m in missing:
        print(m)
    return 1 if missing else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
