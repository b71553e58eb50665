"""A compact segmentation network for CPUs: about 1 M parameters, most work at 1/8 and 1/16 scale,
two skip connections, prediction at 1/4 scale upsampled bilinearly."""
import torch
from torch import nn
from torch.nn import functional as F


def conv(cin, cout, stride=1, dilation=1):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, dilation, dilation, bias=False), nn.BatchNorm2d(cout),
                         nn.ReLU(inplace=True))


class Residual(nn.Module):
    def __init__(self, channels, dilation=1):
        super().__init__()
        self.body = nn.Sequential(conv(channels, channels, dilation=dilation),
                                  nn.Conv2d(channels, channels, 3, 1, dilation, dilation, bias=False),
                                  nn.BatchNorm2d(channels))

    def forward(self, x):
        return F.relu(x + self.body(x))


class CompactSegNet(nn.Module):
    def __init__(self, class_count, width=32, in_channels=3):
        super().__init__()
        w = width
        self.stem = nn.Sequential(conv(in_channels, w // 2, 2), conv(w // 2, w, 2))  # 1/4
        self.down8 = nn.Sequential(conv(w, 2 * w, 2), Residual(2 * w))  # 1/8
        self.down16 = nn.Sequential(conv(2 * w, 4 * w, 2), Residual(4 * w), Residual(4 * w, 2))  # 1/16
        self.context = nn.Sequential(conv(4 * w, 4 * w, 2), Residual(4 * w, 2), Residual(4 * w, 4))  # 1/32
        self.up16 = conv(8 * w, 2 * w)
        self.up8 = conv(4 * w, w)
        self.up4 = conv(2 * w, w)
        self.classifier = nn.Conv2d(w, class_count, 1)

    def forward(self, x):
        size = x.shape[-2:]
        s4 = self.stem(x)
        s8 = self.down8(s4)
        s16 = self.down16(s8)
        s32 = self.context(s16)
        y = self.up16(torch.cat([F.interpolate(s32, size=s16.shape[-2:], mode="bilinear", align_corners=False), s16], 1))
        y = self.up8(torch.cat([F.interpolate(y, size=s8.shape[-2:], mode="bilinear", align_corners=False), s8], 1))
        y = self.up4(torch.cat([F.interpolate(y, size=s4.shape[-2:], mode="bilinear", align_corners=False), s4], 1))
        return F.interpolate(self.classifier(y), size=size, mode="bilinear", align_corners=False)
