"""The 3D view: the scene as pure data (``scene``) and the one adapter to viser (``adapter``)."""
