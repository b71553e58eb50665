"""FCN32s, FCN16s and FCN8s on a VGG16 backbone (Long et al.; the paper's network).

Layer names follow torchvision's VGG16 `features` indices, so a local VGG16 state dict
(`initial_weights`) loads into `features`; nothing is downloaded.  Unlike the original (padding
100, cropping), inputs are padded to a multiple of 32 and the output cropped back, so any size works."""
import torch
from torch import nn
from torch.nn import functional as F

VGG16 = [64, 64, "M", 128, 128, "M", 256, 256, 256, "M", 512, 512, 512, "M", 512, 512, 512, "M"]


def vgg16_features():
    layers, channels = [], 3
    for item in VGG16:
        if item == "M":
            layers.append(nn.MaxPool2d(2, 2, ceil_mode=True))
        else:
            layers += [nn.Conv2d(channels, item, 3, padding=1), nn.ReLU(inplace=True)]
            channels = item
    return nn.Sequential(*layers)


class _FCN(nn.Module):
    skips = ()  # which pool outputs join the score: 3 (pool3) and 4 (pool4)

    def __init__(self, class_count, initial_weights=None):
        super().__init__()
        self.features = vgg16_features()
        self.head = nn.Sequential(nn.Conv2d(512, 4096, 7, padding=3), nn.ReLU(inplace=True), nn.Dropout2d(),
                                  nn.Conv2d(4096, 4096, 1), nn.ReLU(inplace=True), nn.Dropout2d(),
                                  nn.Conv2d(4096, class_count, 1))
        self.score_pool4 = nn.Conv2d(512, class_count, 1) if 4 in self.skips else None
        self.score_pool3 = nn.Conv2d(256, class_count, 1) if 3 in self.skips else None
        for score in (self.score_pool4, self.score_pool3):
            if score is not None:
                nn.init.zeros_(score.weight)
                nn.init.zeros_(score.bias)
        if initial_weights:
            state = torch.load(initial_weights, map_location="cpu", weights_only=True)
            features = {k[len("features."):]: v for k, v in state.items() if k.startswith("features.")}
            self.features.load_state_dict(features)

    def forward(self, x):
        height, width = x.shape[-2:]
        x = F.pad(x, (0, (-width) % 32, 0, (-height) % 32))
        pools = {}
        for index, layer in enumerate(self.features):
            x = layer(x)
            if index == 16:
                pools[3] = x
            elif index == 23:
                pools[4] = x
        score = self.head(x)
        if self.score_pool4 is not None:
            score = F.interpolate(score, size=pools[4].shape[-2:], mode="bilinear", align_corners=False)
            score = score + self.score_pool4(pools[4])
        if self.score_pool3 is not None:
            score = F.interpolate(score, size=pools[3].shape[-2:], mode="bilinear", align_corners=False)
            score = score + self.score_pool3(pools[3])
        score = F.interpolate(score, size=(x.shape[-2] * 32, x.shape[-1] * 32) if not self.skips else
                              (pools[3].shape[-2] * 8, pools[3].shape[-1] * 8) if 3 in self.skips else
                              (pools[4].shape[-2] * 16, pools[4].shape[-1] * 16), mode="bilinear", align_corners=False)
        return score[..., :height, :width]


class FCN32s(_FCN):
    skips = ()


class FCN16s(_FCN):
    skips = (4,)


class FCN8s(_FCN):
    skips = (4, 3)
