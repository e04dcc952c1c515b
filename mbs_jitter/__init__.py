"""mbs-jitter: spacecraft micro-vibration and pointing-jitter analysis."""

__version__ = "0.1.0"
