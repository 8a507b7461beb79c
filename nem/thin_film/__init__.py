"""The thin-film (lubrication) model of spin coating, with evaporation: ``--solver lubrication``.

``equation`` (finite-volume fluxes and right-hand side), ``evaporation`` (Meyerhofer's solvent
and solids, η(c)), ``fibres`` (the quasi-steady apparent viscosity), ``stepper`` (the driver's
stepper). docs/thin_film.md says what the model is and where its evidence lives.
"""
