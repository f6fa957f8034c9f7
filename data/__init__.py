"""wavechain's sample data, installed as the package data ``wavebase.sample_data``
(``wavebase.samples``); this file only makes the folder a package for the wheel."""
