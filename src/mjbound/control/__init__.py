"""Controllers: the interface (`base`), the registry of names (`registry`), the contact
filter and gait phase (`phase`), and the controllers themselves.

This package's ``__init__`` imports nothing: the config layer reads the registry's
names without loading any controller.
"""
