"""Models by name; every one maps (N, 3, H, W) to (N, classes, H, W) for any H, W."""
from .compact import CompactSegNet
from .fcn import FCN8s, FCN16s, FCN32s
from .torchfcn_layout import TORCHFCN_MODELS

MODELS = {"compact": CompactSegNet, "fcn32s": FCN32s, "fcn16s": FCN16s, "fcn8s": FCN8s, **TORCHFCN_MODELS}


def make_model(name, class_count, **kwargs):
    if name not in MODELS:
        raise ValueError(f"unknown model '{name}' (known: {', '.join(sorted(MODELS))})")
    return MODELS[name](class_count, **kwargs)
