"""The landmark-adapted basis and its matching (Panine, Kirgo and Ovsjanikov, CGF 2022)."""
