"""File helpers of vbi_exudyn: ``datafile`` (TOML with one-line errors), ``jsonout``
(standard JSON: non-finite floats as null), ``cache`` (the on-disk modal-basis cache)."""
