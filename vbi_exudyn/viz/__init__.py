"""Figures of results: ``plots`` (Fig. 3, overlays, Fig. 5), ``deformed`` (Fig. 4, VTK
series), ``figures`` (the one atomic PNG writer). Object-oriented matplotlib: importing
these modules chooses no backend. Viz never imports the studies; it takes plain values.
"""
