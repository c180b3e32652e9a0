"""Interface laws: pure traction functions of one bond or contact (scalars + a history row).

``czm``: triangular cohesive zone law with fatigue (paper Eqs. 1-3).
``mohr_coulomb``: penalty contact with a Coulomb-capped tangential spring.
"""
