"""The renderer: offscreen GL backend, pyrender adapter, two-pass ink shaders.

:mod:`.backend` picks EGL, OSMesa or pyglet before OpenGL is imported;
:mod:`.program` computes, GL-free, what the shaders are given (attributes, defines, uniforms);
:mod:`.pyrender_adapter` is the only module that touches pyrender's private
attributes; :mod:`.renderer` holds :class:`InkRenderer`; GLSL lives in
``shaders/``.
"""
