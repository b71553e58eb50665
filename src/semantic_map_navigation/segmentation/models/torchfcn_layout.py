"""FCN32s, FCN16s and FCN8s laid out as torchfcn lays them out, so that a lab's existing torchfcn
state dicts load as they are: torchfcn's layer names (conv1_1 ... conv5_3, fc6, fc7, score_fr,
score_pool4, score_pool3, upscore, upscore2, upscore8, upscore16, upscore_pool4), its padding of 100
before the first convolution, its transposed-convolution upsampling and its fixed crop offsets.

These are this package's own module definitions, written from that published layout; torchfcn's
models take BGR images with the ImageNet BGR mean subtracted and no scaling (TORCHFCN_MEAN_BGR).
"""
import torch
from torch import nn

TORCHFCN_MEAN_BGR = (104.00698793, 116.66876762, 122.67891434)
_BLOCKS = [(1, 3, 64, 2), (2, 64, 128, 2), (3, 128, 256, 3), (4, 256, 512, 3), (5, 512, 512, 3)]


class _TorchfcnBase(nn.Module):
    def __init__(self, class_count, width_divisor=1):
        """`width_divisor` > 1 narrows every layer (tests only: torchfcn's models have 1)."""
        super().__init__()
        narrow = (lambda channels: max(1, channels // width_divisor))
        self.pool_channels = {block: narrow(cout) for block, _, cout, _ in _BLOCKS}
        for block, cin, cout, convs in _BLOCKS:
            for k in range(1, convs + 1):
                padding = 100 if (block, k) == (1, 1) else 1
                source = cin if block == 1 and k == 1 else narrow(cin if k == 1 else cout)
                setattr(self, f"conv{block}_{k}", nn.Conv2d(source, narrow(cout), 3, padding=padding))
                setattr(self, f"relu{block}_{k}", nn.ReLU(inplace=True))
            setattr(self, f"pool{block}", nn.MaxPool2d(2, stride=2, ceil_mode=True))
        self.fc6, self.relu6, self.drop6 = nn.Conv2d(narrow(512), narrow(4096), 7), nn.ReLU(inplace=True), nn.Dropout2d()
        self.fc7, self.relu7, self.drop7 = nn.Conv2d(narrow(4096), narrow(4096), 1), nn.ReLU(inplace=True), nn.Dropout2d()
        self.score_fr = nn.Conv2d(narrow(4096), class_count, 1)

    def _features(self, x):
        pools = {}
        for block, _, _, convs in _BLOCKS:
            for k in range(1, convs + 1):
                x = getattr(self, f"relu{block}_{k}")(getattr(self, f"conv{block}_{k}")(x))
            x = getattr(self, f"pool{block}")(x)
            pools[block] = x
        x = self.drop6(self.relu6(self.fc6(x)))
        x = self.drop7(self.relu7(self.fc7(x)))
        return self.score_fr(x), pools


def _crop(tensor, offset, like):
    return tensor[:, :, offset:offset + like.size(2), offset:offset + like.size(3)]


class TorchfcnFCN32s(_TorchfcnBase):
    def __init__(self, class_count, width_divisor=1):
        super().__init__(class_count, width_divisor)
        self.upscore = nn.ConvTranspose2d(class_count, class_count, 64, stride=32, bias=False)

    def forward(self, x):
        score, _ = self._features(x)
        return _crop(self.upscore(score), 19, x).contiguous()


class TorchfcnFCN16s(_TorchfcnBase):
    def __init__(self, class_count, width_divisor=1):
        super().__init__(class_count, width_divisor)
        self.score_pool4 = nn.Conv2d(self.pool_channels[4], class_count, 1)
        self.upscore2 = nn.ConvTranspose2d(class_count, class_count, 4, stride=2, bias=False)
        self.upscore16 = nn.ConvTranspose2d(class_count, class_count, 32, stride=16, bias=False)

    def forward(self, x):
        score, pools = self._features(x)
        upscore2 = self.upscore2(score)
        score = upscore2 + _crop(self.score_pool4(pools[4]), 5, upscore2)
        return _crop(self.upscore16(score), 27, x).contiguous()


class TorchfcnFCN8s(_TorchfcnBase):
    pool_scales = (1.0, 1.0)  # FCN8sAtOnce scales pool4 by 0.01 and pool3 by 0.0001 first

    def __init__(self, class_count, width_divisor=1):
        super().__init__(class_count, width_divisor)
        self.score_pool4 = nn.Conv2d(self.pool_channels[4], class_count, 1)
        self.score_pool3 = nn.Conv2d(self.pool_channels[3], class_count, 1)
        self.upscore2 = nn.ConvTranspose2d(class_count, class_count, 4, stride=2, bias=False)
        self.upscore_pool4 = nn.ConvTranspose2d(class_count, class_count, 4, stride=2, bias=False)
        self.upscore8 = nn.ConvTranspose2d(class_count, class_count, 16, stride=8, bias=False)

    def forward(self, x):
        score, pools = self._features(x)
        upscore2 = self.upscore2(score)
        score = upscore2 + _crop(self.score_pool4(pools[4] * self.pool_scales[0]), 5, upscore2)
        upscore_pool4 = self.upscore_pool4(score)
        score = upscore_pool4 + _crop(self.score_pool3(pools[3] * self.pool_scales[1]), 9, upscore_pool4)
        return _crop(self.upscore8(score), 31, x).contiguous()


class TorchfcnFCN8sAtOnce(TorchfcnFCN8s):
    pool_scales = (0.01, 0.0001)


TORCHFCN_MODELS = {"torchfcn_fcn32s": TorchfcnFCN32s, "torchfcn_fcn16s": TorchfcnFCN16s,
                   "torchfcn_fcn8s": TorchfcnFCN8s, "torchfcn_fcn8s_at_once": TorchfcnFCN8sAtOnce}


def torchfcn_model_name(state_dict, model_name=None):
    """Which torchfcn model a state dict is (by its layers), or None when it is not torchfcn's.
    FCN8s and FCN8sAtOnce have the same layers: `model_name` (~model_name) tells them apart."""
    if not isinstance(state_dict, dict) or "conv1_1.weight" not in state_dict or "score_fr.weight" not in state_dict:
        return None
    for name in (model_name, f"torchfcn_{model_name}"):  # JSK's ~model_name says fcn8s, fcn8s_at_once, ...
        if name in TORCHFCN_MODELS:
            return name
    if "upscore8.weight" in state_dict:
        return "torchfcn_fcn8s"
    if "upscore16.weight" in state_dict:
        return "torchfcn_fcn16s"
    return "torchfcn_fcn32s"


def torchfcn_state_dict(loaded):
    """The state dict inside what torch.load gave: itself, or torchfcn's trainer checkpoint's
    'model_state_dict'."""
    if isinstance(loaded, dict) and isinstance(loaded.get("model_state_dict"), dict):
        return loaded["model_state_dict"]
    return loaded


def class_count_of(state_dict):
    return int(torch.as_tensor(state_dict["score_fr.weight"]).shape[0])
