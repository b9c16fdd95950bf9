"""Bad variants of a file or a YAML document, for the bad-input table (rosstuhl_sim.bad_inputs).

:func:`file_variants` damages a file as a whole (missing, a directory, a
FIFO, binary, truncated, nested 50 000 deep, ...); :func:`leaf_variants`
changes one value of a valid YAML document at a time (a string where a
number belongs, NaN, 1 MB strings, lists of the wrong size) and adds
unknown keys.  Each variant says whether the loader must refuse it or may
take it (a *probe*: a negative offset can be valid, a traceback never is).
"""
import copy
import os
import random

import yaml

MB = 1 << 20
NAN = float("nan")
#: Stands for a 512 KiB string in a document until :func:`dump` writes it (emitting it through PyYAML takes
#: seconds); half the 1 MiB most loaders take, so that the loader, not its size cap, must refuse it.
BIG = "BIG_STRING_OF_HALF_A_MEGABYTE"
BIG_SIZE = MB // 2
#: Stands for a list of 10^4 ones until :func:`dump` writes it (PyYAML takes seconds for 10^5: not the loader's fault).
LONG = "LONG_LIST_OF_ONES"


#: path -> (content, mode) of the variant files not written yet (see :func:`write`).
PENDING = {}


def write(path, data, mode=None):
    """``path``, whose content (bytes, text, or a callable giving either) :func:`realize` writes later.

    A case writes its own file when it is judged, so a sample of the
    corpus writes only the files of its sample.
    """
    PENDING[path] = (data, mode)
    return path


def realize(*paths):
    """Write the pending files among ``paths`` (and chmod them to their mode)."""
    for path in paths:
        item = PENDING.pop(path, None)
        if item is None:
            continue
        data, mode = item
        data = data() if callable(data) else data
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode("utf-8"))
        if mode is not None:
            os.chmod(path, mode)


_write = write


def _alias_bomb():
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def file_variants(folder, good_text, suffix=".yaml", empty_ok=False, text=True, mode=None, bytes_ok=False):
    """(name, path, probe) of whole-file damage to ``good_text``; files are written into ``folder``.

    ``empty_ok``: an empty file is valid (every key has a default); ``text``:
    the format is text (YAML and the like), so text-level damage applies;
    ``mode``: the files' mode (0o600 for key files); ``bytes_ok``: any bytes
    of a sane length are a valid file (a key), so garbage and flipped bytes
    are probes.
    """
    def write(path, data):
        return _write(path, data, mode)
    rng = random.Random(21)
    good = good_text.encode("utf-8") if isinstance(good_text, str) else good_text
    half = len(good) // 2
    out = [("missing file", os.path.join(folder, "missing" + suffix), False)]
    adir = os.path.join(folder, "a_directory" + suffix)
    os.makedirs(adir, exist_ok=True)
    out.append(("a directory", adir, False))
    fifo = os.path.join(folder, "a_fifo" + suffix)
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    out.append(("a FIFO (no writer)", fifo, False))
    out.append(("/dev/zero", "/dev/zero", False))
    out.append(("/dev/null", "/dev/null", empty_ok))
    out.append(("empty file", write(os.path.join(folder, "empty" + suffix), b""), empty_ok))
    out.append(("binary garbage", write(os.path.join(folder, "binary" + suffix),
                                        bytes(rng.getrandbits(8) for _ in range(4096))), bytes_ok))
    out.append(("truncated at half", write(os.path.join(folder, "half" + suffix), good[:half]), True))
    out.append(("truncated at 10 bytes", write(os.path.join(folder, "ten" + suffix), good[:10]), True))
    flipped = bytearray(good)
    for k in range(0, len(flipped), max(1, len(flipped) // 16)):
        flipped[k] ^= 0xFF
    out.append(("every 16th byte flipped", write(os.path.join(folder, "flipped" + suffix), bytes(flipped)),
                bytes_ok))
    out.append(("8 MB of padding", write(os.path.join(folder, "huge" + suffix),
                                         lambda: (b"#" + b"x" * 1023 + b"\n") * 8192 + good), True))
    if not text:
        return out
    out += [
        ("cut inside a list", write(os.path.join(folder, "cut" + suffix), good[:half] + b"\n[1, 2"), False),
        ("invalid UTF-8", write(os.path.join(folder, "utf8" + suffix), b"# \xff\xfe\xfd\n" + good), False),
        ("NUL bytes", write(os.path.join(folder, "nul" + suffix), good[:half] + b"\x00\x00" + good[half:]), False),
        ("a list", write(os.path.join(folder, "list" + suffix), b"- 1\n- 2\n"), False),
        ("a number", write(os.path.join(folder, "number" + suffix), b"42\n"), False),
        ("a string", write(os.path.join(folder, "string" + suffix), b"hello\n"), False),
        ("a 1 MB string", write(os.path.join(folder, "mbstring" + suffix), lambda: b"x" * MB + b"\n"), False),
        ("lists nested 50000 deep", write(os.path.join(folder, "deep_list" + suffix),
                                          lambda: b"[" * 50000 + b"]" * 50000), False),
        ("mappings nested 20000 deep", write(os.path.join(folder, "deep_map" + suffix),
                                             b"{a: " * 20000 + b"1" + b"}" * 20000), False),
        ("alias bomb (9^9 strings)", write(os.path.join(folder, "bomb" + suffix), _alias_bomb()), False),
        ("python object tag", write(os.path.join(folder, "tag" + suffix),
                                    b"!!python/object/apply:os.system ['true']\n"), False),
        ("tabs for indentation", write(os.path.join(folder, "tabs" + suffix), b"a:\n\tb: 1\n"), False),
        ("duplicate mapping colon", write(os.path.join(folder, "colon" + suffix), b"a: b: c\n"), False),
    ]
    return out


def leaves(doc, path=()):
    """(path, value) of every scalar or list of scalars in ``doc`` (mappings and lists of mappings walked)."""
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from leaves(value, path + (key,))
    elif isinstance(doc, list) and any(isinstance(v, (dict, list)) for v in doc):
        for k, value in enumerate(doc):
            yield from leaves(value, path + (k,))
    else:
        yield path, doc


def mappings(doc, path=()):
    """The paths of every mapping in ``doc`` (the root included)."""
    if isinstance(doc, dict):
        yield path
        for key, value in doc.items():
            yield from mappings(value, path + (key,))
    elif isinstance(doc, list):
        for k, value in enumerate(doc):
            yield from mappings(value, path + (k,))


def replaced(doc, path, value):
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


_DELETE = object()


def key_name(path):
    """The last mapping key on ``path`` (what an error message must name)."""
    for key in reversed(path):
        if isinstance(key, str):
            return key
    return ""


def _number_values(value):
    must = [("a word", "abc"), ("NaN", NAN), ("a list", [1]), ("a mapping", {"x": 1}), ("a 512 KB string", BIG)]
    probe = [("null", None), ("-1", -1), ("0", 0), ("1e300", 1e300), ("-1e300", -1e300), ("inf", float("inf"))]
    if isinstance(value, float):
        probe.append(("an integer", int(value)))
    return must, probe


def _values(value):
    """(must-refuse, probe) replacement values for a leaf holding ``value``."""
    if isinstance(value, bool):
        return [("a word", "maybe"), ("a list", [True]), ("a mapping", {"x": 1})], [("2", 2), ("null", None)]
    if isinstance(value, (int, float)):
        return _number_values(value)
    if isinstance(value, str):
        return [("a list", [value]), ("a mapping", {"x": 1})], [
            ("a number", 123), ("empty", ""), ("a 512 KB string", BIG), ("null", None), ("NUL", "a\x00b")]
    if isinstance(value, list):
        numeric = bool(value) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        must = [("a mapping", {"x": 1}), ("nested list", [value])]
        if numeric:
            must += [("an element NaN", [NAN] + value[1:]), ("an element a word", ["abc"] + value[1:]),
                     ("a number", 5)]
        return must, [("empty", []), ("one more element", value + value[:1]), ("10^4 elements", LONG)]
    return [("a mapping", {"x": 1})], [("a word", "abc"), ("a number", 1.5), ("NaN", NAN)]


def leaf_variants(doc, unknown_refused=True, max_leaves=60, free_maps=(), open_maps=()):
    """(name, document, probe, key) of one-value changes of ``doc`` (a parsed valid document).

    ``key`` is what a refusal must name ("" for a deleted key: the loader may
    name what is now missing in its own words); ``free_maps``: paths of
    mappings whose keys are data (place names), where a new key is no mistake;
    ``open_maps``: paths of mappings that take extra keys on purpose (a
    calibration's top level: third-party files carry keys of their own).
    """
    out = []
    for path, value in list(leaves(doc))[:max_leaves]:
        where = ".".join(str(p) for p in path)
        key = key_name(path[:-1] if path[:-1] in free_maps else path)
        must, probe = _values(value)
        for label, new in must:
            out.append((f"{where} = {label}", replaced(doc, path, new), False, key))
        for label, new in probe:
            out.append((f"{where} = {label}", replaced(doc, path, new), True, key))
    for path in mappings(doc):
        where = ".".join(str(p) for p in path) or "top level"
        node = doc
        for key in path:
            node = node[key]
        out.append((f"{where}: unknown key", replaced(doc, path + ("bogus_key",), 1),
                    not unknown_refused or path in free_maps or path in open_maps, "bogus_key"))
        for key in list(node)[:12]:
            out.append((f"{where}: {key} missing", replaced(doc, path + (key,), _DELETE), True, ""))
    return out


def dump(doc, **options):
    """YAML text of ``doc``, with :data:`BIG` written as a string of 1 MB."""
    text = yaml.safe_dump(doc, sort_keys=False, width=1 << 30, **options)
    return text.replace(BIG, "x" * BIG_SIZE).replace(LONG, "[" + ", ".join(["1"] * 10 ** 4) + "]")


def dump_json(doc):
    import json
    return json.dumps(doc).replace(f'"{BIG}"', '"' + "x" * BIG_SIZE + '"').replace(
        f'"{LONG}"', "[" + ", ".join(["1"] * 10 ** 4) + "]")
