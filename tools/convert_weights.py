#!/usr/bin/python3
"""Converts a PyTorch checkpoint (.pt, .pth, .ckpt) into a .safetensors file that matchloc reads.

    convert_weights.py CHECKPOINT OUTPUT.safetensors [--state-dict KEY] [--prefix P]... [--drop GLOB]...

The state dict is found in the checkpoint: a plain dict of tensors (a torch.save of
model.state_dict()), or the entry `state_dict` (Lightning), `model_state_dict`, `model`, `net`,
`params` or `weights` of a training checkpoint (--state-dict KEY picks another one; dots descend
into nested dicts). Prefixes that every name carries are stripped: `module.` (nn.DataParallel),
`matcher.` (LoFTR's Lightning wrapper) and `model.`, then each --prefix. --drop removes tensors
whose (stripped) name matches a glob, e.g. --drop 'fine_matcher.*'.

Tensors are written as stored (F32, F16, BF16, F64, I64, I32, I16, I8, U8, BOOL), names sorted,
C-order little-endian data, `__metadata__` naming the source file and state dict. Needs only
torch (Debian's python3-torch); no safetensors package.

Exit status: 0 on success; 2 for a file that is not a checkpoint, holds no state dict, or whose
tensors cannot be written (the message on stderr names the file and the problem); 3 when
PyTorch is not installed.
"""

import argparse
import fnmatch
import json
import os
import pickle
import struct
import sys


# Where training checkpoints keep the model's weights, in the order they are tried.
STATE_DICT_KEYS = ("state_dict", "model_state_dict", "model", "net", "params", "weights")
# Prefixes that wrappers add to every name.
WRAPPER_PREFIXES = ("module.", "matcher.", "model.")

torch = None  # imported by import_torch(), after the checks that need no torch

# torch.dtype names -> safetensors dtypes.
DTYPE_NAMES = {"float32": "F32", "float16": "F16", "bfloat16": "BF16", "float64": "F64",
               "int64": "I64", "int32": "I32", "int16": "I16", "int8": "I8", "uint8": "U8",
               "bool": "BOOL"}


class ConversionError(Exception):
    """A problem with the user's file: reported on one line, exit status 2."""


def check_file_kind(path):
    """Rejects what torch.save never writes before paying for importing torch."""
    try:
        with open(path, "rb") as f:
            start = f.read(4)
    except FileNotFoundError:
        raise ConversionError("no such file") from None
    except OSError as error:
        raise ConversionError(f"cannot be read: {error.strerror}") from None
    # torch.save writes a zip archive (PyTorch >= 1.6) or, before that, a pickle stream.
    if not (start == b"PK\x03\x04" or start[:1] == b"\x80"):
        raise ConversionError("not a readable PyTorch checkpoint (neither a zip archive nor a "
                              "pickle stream)")


def import_torch():
    global torch
    try:
        import torch
    except ImportError:
        print("convert_weights.py needs PyTorch (Debian: apt install python3-torch)",
              file=sys.stderr)
        sys.exit(3)


def load_checkpoint(path, weights_only):
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as error:
        if weights_only or "Weights only load failed" not in str(error):
            raise ConversionError("not a PyTorch checkpoint, or one holding more than tensors "
                                  "and plain containers (" + first_line(error) + ")") from None
    except Exception as error:  # torch raises RuntimeError, EOFError, zipfile errors...
        raise ConversionError("not a readable PyTorch checkpoint (" + first_line(error) + ")") \
            from None
    # Checkpoints of training runs pickle more than tensors (optimiser, scaler, config
    # objects): the full unpickler runs code from the file, so say that it did.
    print(f"{path}: unpickled in full (it holds more than tensors and plain containers); "
          "convert only checkpoints from a source you trust", file=sys.stderr)
    try:
        return torch.load(path, map_location="cpu")
    except Exception as error:
        raise ConversionError("could not be unpickled (" + first_line(error) + ")") from None


def first_line(error):
    text = str(error).strip().splitlines()
    return (type(error).__name__ + ": " + text[-1]) if text else type(error).__name__


def is_state_dict(value):
    return isinstance(value, dict) and bool(value) and all(
        isinstance(v, torch.Tensor) for v in value.values())


def find_state_dict(checkpoint, key):
    """The dict of tensors in the checkpoint, and where it was found."""
    if isinstance(checkpoint, torch.nn.Module):
        return checkpoint.state_dict(), "the module's state_dict()"
    if key:
        value = checkpoint
        for part in key.split("."):
            if not isinstance(value, dict) or part not in value:
                raise ConversionError(f"no entry '{key}' (top-level keys: {describe_keys(checkpoint)})")
            value = value[part]
        if not is_state_dict(value):
            raise ConversionError(f"'{key}' is not a dict of tensors")
        return value, key
    if is_state_dict(checkpoint):
        return checkpoint, "the top-level dict"
    if isinstance(checkpoint, dict):
        for candidate in STATE_DICT_KEYS:
            if is_state_dict(checkpoint.get(candidate)):
                return checkpoint[candidate], candidate
    raise ConversionError("no state dict found: expected a dict of tensors or one of the entries "
                          f"{', '.join(STATE_DICT_KEYS)} (top-level keys: {describe_keys(checkpoint)}); "
                          "name it with --state-dict")


def describe_keys(value):
    if not isinstance(value, dict):
        return f"none, it is a {type(value).__name__}"
    keys = [str(k) for k in value]
    return ", ".join(keys[:12]) + (", ..." if len(keys) > 12 else "")


def strip_prefixes(tensors, extra_prefixes):
    """Removes the wrapper prefixes that every name carries, then each requested prefix."""
    names = list(tensors)
    stripped = []
    changed = True
    while changed:
        changed = False
        for prefix in WRAPPER_PREFIXES:
            if names and all(n.startswith(prefix) for n in names):
                names = [n[len(prefix):] for n in names]
                stripped.append(prefix)
                changed = True
    for prefix in extra_prefixes:
        if not any(n.startswith(prefix) for n in names):
            raise ConversionError(f"no tensor name starts with --prefix '{prefix}'")
        names = [n[len(prefix):] if n.startswith(prefix) else n for n in names]
        stripped.append(prefix)
    renamed = dict(zip(names, tensors.values()))
    if len(renamed) != len(tensors):
        raise ConversionError("stripping the prefixes " + ", ".join(stripped) +
                              " makes two tensor names equal")
    return renamed, stripped


def drop_tensors(tensors, patterns):
    for pattern in patterns:
        matched = [n for n in tensors if fnmatch.fnmatchcase(n, pattern)]
        if not matched:
            raise ConversionError(f"no tensor name matches --drop '{pattern}'")
        for name in matched:
            del tensors[name]
    if not tensors:
        raise ConversionError("--drop removed every tensor")
    return tensors


def tensor_bytes(tensor):
    data = tensor.detach().cpu().contiguous().reshape(-1)
    if data.dtype == torch.bfloat16:  # numpy has no bfloat16: its bits travel as int16
        data = data.view(torch.int16)
    array = data.numpy()
    return array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes()


def safetensors_bytes(tensors, metadata):
    header = {"__metadata__": metadata}
    chunks = []
    offset = 0
    for name in sorted(tensors):
        tensor = tensors[name]
        dtype = str(tensor.dtype).replace("torch.", "")
        if dtype not in DTYPE_NAMES:
            raise ConversionError(f"tensor '{name}' has dtype {dtype}, which safetensors "
                                  "files for matchloc do not store")
        data = tensor_bytes(tensor)
        header[name] = {"dtype": DTYPE_NAMES[dtype], "shape": list(tensor.shape),
                        "data_offsets": [offset, offset + len(data)]}
        chunks.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 8)  # the data section starts 8-byte aligned, as safetensors pads
    return struct.pack("<Q", len(text)) + text + b"".join(chunks)


def write_atomically(path, data):
    temporary = path + ".partial"
    try:
        with open(temporary, "wb") as out:
            out.write(data)
        os.replace(temporary, path)
    except OSError as error:
        raise ConversionError(f"cannot write {path}: {error.strerror}") from None


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        description="Convert a PyTorch checkpoint into a .safetensors file for matchloc.")
    parser.add_argument("checkpoint", help=".pt, .pth or .ckpt file")
    parser.add_argument("output", help="the .safetensors file to write")
    parser.add_argument("--state-dict", default="",
                        help="entry holding the weights (dots descend into nested dicts)")
    parser.add_argument("--prefix", action="append", default=[],
                        help="also strip this prefix from the names that carry it (repeatable)")
    parser.add_argument("--drop", action="append", default=[],
                        help="leave out tensors whose stripped name matches this glob (repeatable)")
    parser.add_argument("--weights-only", action="store_true",
                        help="refuse checkpoints that need the full unpickler")
    return parser.parse_args(argv)


def main(argv):
    args = parse_arguments(argv)
    try:
        check_file_kind(args.checkpoint)
        import_torch()
        checkpoint = load_checkpoint(args.checkpoint, args.weights_only)
        state_dict, found_in = find_state_dict(checkpoint, args.state_dict)
        tensors, stripped = strip_prefixes(state_dict, args.prefix)
        tensors = drop_tensors(tensors, args.drop)
        metadata = {"source": os.path.basename(args.checkpoint), "state_dict": found_in,
                    "converted_by": "matchloc tools/convert_weights.py"}
        if stripped:
            metadata["stripped_prefixes"] = " ".join(stripped)
        write_atomically(args.output, safetensors_bytes(tensors, metadata))
    except ConversionError as error:
        print(f"{args.checkpoint}: {error}", file=sys.stderr)
        return 2
    print(f"{args.output}: {len(tensors)} tensors from {found_in}" +
          (f", prefixes stripped: {' '.join(stripped)}" if stripped else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
