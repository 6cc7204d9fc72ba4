# Directional albedo of the sheen lobe (colour 1, roughness r) with two visibility terms: the
# Conty-Kulla fit (KHR_materials_sheen's text, Himalaya's table and both renderers' punctual
# sheen) and Ashikhmin's (what the Sample Viewer's IBL sampler puts into its Charlie LUT).
import math, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
src = open(os.path.join(HERE, "../../../scripts/gen_sheen_albedo.py")).read().split("\nrows = []")[0]
g = {}; exec(src, g)
def albedo_ash(mu, r, T=160, P=80):
    ag = r*r; inv = 1/ag; v = (math.sqrt(1-mu*mu), 0, mu); tot = 0
    for i in range(T):
        th = (i+.5)*(math.pi/2)/T; st, ct = math.sin(th), math.cos(th)
        for j in range(P):
            ph = (j+.5)*math.pi/P; l = (st*math.cos(ph), st*math.sin(ph), ct)
            h = (v[0]+l[0], v[1]+l[1], v[2]+l[2]); hn = math.sqrt(sum(x*x for x in h)); nh = h[2]/hn
            d = (2+inv)*max(1-nh*nh, 0)**(0.5*inv)/(2*math.pi)
            vis = min(1/(4*(ct+mu-ct*mu)), 1.0)
            tot += d*vis*ct*st
    return tot*(math.pi/2/T)*(math.pi/P)*2
for mu in [1.0, 0.7, 0.5, 0.3, 0.2, 0.1, 0.05]:
    a = g['albedo'](mu, 0.5); b = albedo_ash(mu, 0.5)
    print(f"NdotV {mu:4.2f}: Conty-Kulla {a:.4f}  Ashikhmin {b:.4f}  ratio {b/a:.2f}")
