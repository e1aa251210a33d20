"""Mass attenuation coefficients by xraylib for soller's radiation test (tests/radiation.rs).

Reads a JSON list of {"element": "Pb", "energy_kev": 140.5} and prints a JSON object
{"xraylib": version, "mu_rho_cm2_g": [...]} with xraylib.CS_Total (photoelectric +
Rayleigh + Compton, cm2/g) for each, the same definition as soller's "total with coherent".
"""

import json
import sys

import xraylib


def main():
    with open(sys.argv[1]) as f:
        queries = json.load(f)
    out = []
    for q in queries:
        z = xraylib.SymbolToAtomicNumber(q["element"])
        out.append(xraylib.CS_Total(z, float(q["energy_kev"])))
    print(json.dumps({"xraylib": xraylib.__version__, "mu_rho_cm2_g": out}))


if __name__ == "__main__":
    main()
