"""The Unity package (`unity_package/`) as Unity's Package Manager takes it: a `.meta`
file for every asset (`meta.py`) and an npm-pack tarball (`pack.py`)."""
