"""The track: irregularity spectra and samples, and the contact layout.

``spectra``       one-sided PSDs (German high-speed low/high interference, FRA classes)
``sampling``      spectral-representation samples of a spectrum over a wavelength band
``irregularity``  :class:`~vbi_exudyn.track.irregularity.TrackIrregularity`: r_v, r_a, r_c
                  and their x-derivatives, run-in ramp, CSV profiles
``layout``        :class:`~vbi_exudyn.track.layout.ContactLayout`: the constraint rows of
                  a train, their rail rows (the one rail-row evaluator) and irregularity
                  weights, on/off bridge — the one source both solvers use

Layer: above ``io`` and ``_util``, below ``vehicles`` (vehicle models declare their
local :class:`~vbi_exudyn.track.layout.ContactRows`).
"""
