"""Live interfaces: the streaming causal retargeter, ZMQ transport and the wire schema (docs/streaming.md)."""

from xmorph.interfaces.runtime import CausalRetargeter, clip_frames
from xmorph.interfaces.schema import VERSION, Frame, MessageError, decode, encode

__all__ = ["CausalRetargeter", "clip_frames", "Frame", "MessageError", "decode", "encode", "VERSION"]
