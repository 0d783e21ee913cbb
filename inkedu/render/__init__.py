"""The renderer: offscreen GL backend, pyrender adapter, two-pass ink shaders.

:mod:`.backend` picks EGL or OSMesa before OpenGL is imported;
:mod:`.pyrender_adapter` is the only module that touches pyrender's private
attributes; :mod:`.renderer` holds :class:`InkRenderer`; GLSL lives in
``shaders/``.
"""
