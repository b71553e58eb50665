"""Checks for command-line arguments and node parameters, written once for both.

Each check takes the raw value and returns it converted, or raises ValueError with what was
expected.  `cli(check)` makes an argparse `type=` of it (argparse then prints the argument's name
with the message); `param(name, value, check)` names a node's ~parameter in the message."""
import argparse
import math
import os


def _number(value, kind):
    try:
        number = kind(value)
    except (TypeError, ValueError):
        raise ValueError(f"expected a{'n integer' if kind is int else ' number'}, got '{value}'") from None
    if kind is float and not math.isfinite(number):
        raise ValueError(f"expected a finite number, got '{value}'")
    return number


def _integer(value):
    if isinstance(value, float) and value.is_integer():  # a YAML 3.0 for a count
        value = int(value)
    return _number(value, int)


def positive_int(value):
    number = _integer(value)
    if number <= 0:
        raise ValueError(f"expected a positive integer, got {number}")
    return number


def non_negative_int(value):
    number = _integer(value)
    if number < 0:
        raise ValueError(f"expected an integer >= 0, got {number}")
    return number


def finite_float(value):
    return _number(value, float)


def positive_float(value):
    number = _number(value, float)
    if number <= 0:
        raise ValueError(f"expected a positive number, got {number:g}")
    return number


def non_negative_float(value):
    number = _number(value, float)
    if number < 0:
        raise ValueError(f"expected a number >= 0, got {number:g}")
    return number


def boolean(value):
    """A flag: true/false (a YAML or rosparam bool; 'true'/'false' written as text on a command line)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false"):
        return value.lower() == "true"
    raise ValueError(f"expected true or false, got '{value}'")


def open_fraction(value):
    """A share strictly between 0 and 1 (a validation share that leaves frames on both sides)."""
    number = _number(value, float)
    if not 0.0 < number < 1.0:
        raise ValueError(f"expected a number between 0 and 1 (both excluded), got {number:g}")
    return number


def unit_interval(value):
    number = _number(value, float)
    if not 0.0 <= number <= 1.0:
        raise ValueError(f"expected a number from 0 to 1, got {number:g}")
    return number


def average_decay(value):
    """0 (no weight average) or a moving average's decay per step, below 1 (at 1 it never moves)."""
    number = _number(value, float)
    if not 0.0 <= number < 1.0:
        raise ValueError(f"expected 0 (off) or a decay from 0 to 1 (1 excluded), got {number:g}")
    return number


def scale_factor(value):
    number = _number(value, float)
    if not 0.0 < number <= 1.0:
        raise ValueError(f"expected a number in (0, 1], got {number:g}")
    return number


def output_file(value):
    """A path to write: its directory must already exist (nothing is written into a typo's tree)."""
    path = str(value)
    if not path:
        raise ValueError("expected a file path, got ''")
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise ValueError(f"the directory '{directory}' of '{path}' does not exist")
    if os.path.isdir(path):
        raise ValueError(f"'{path}' is a directory, a file path is expected")
    return path


def output_directory(value):
    """A directory to create or fill: its parent must already exist."""
    path = str(value)
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise ValueError(f"the parent directory '{parent}' of '{path}' does not exist")
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"'{path}' exists and is not a directory")
    return path


def cli(check):
    """`check` as an argparse type: argparse reports 'argument --x: <message>' and exits 2."""
    def convert(value):
        try:
            return check(value)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
    convert.__name__ = check.__name__  # argparse names the type in some messages
    return convert


def param(name, value, check):
    """A node parameter's value checked; ValueError names the parameter ('~width: expected ...')."""
    try:
        return check(value)
    except ValueError as error:
        raise ValueError(f"{name}: {error}") from None
