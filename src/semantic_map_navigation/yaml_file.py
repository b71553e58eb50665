"""One reader for the package's YAML files (worlds, mappings, datasets): any problem with a file is
one line naming it, raised as the caller's own error type."""
import yaml

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present: several times faster


def read_yaml_file(path, error_type, empty_ok=False, mapping=True):
    """The file's YAML data.  Raises error_type naming the file when it cannot be read, is not
    UTF-8, is not valid YAML, is empty (unless empty_ok: then {}), or is not a mapping (when asked)."""
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.load(stream, Loader=_LOADER)
    except OSError as error:
        raise error_type(f"{path}: cannot read: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise error_type(f"{path}: not a UTF-8 text file (byte {error.start} is 0x{error.object[error.start]:02x})") from error
    except yaml.YAMLError as error:
        raise error_type(f"{path}: not valid YAML: {' '.join(str(error).split())}") from error
    if data is None:
        if empty_ok:
            return {}
        raise error_type(f"{path}: empty file")
    if mapping and not isinstance(data, dict):
        raise error_type(f"{path}: holds a YAML {type(data).__name__}, not a mapping")
    return data
