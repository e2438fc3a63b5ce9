"""Writes the font that all text is drawn in, natively and in the browser: egui's Ubuntu Light
(from the epaint_default_fonts crate) with every glyph, outline, metric and layout table as they
are, and without its TrueType hinting (the glyph programs and the tables only they read). Hinting
is 61 % of the font's brotli bytes, and the browser downloads the font before its first frame;
egui hints an unhinted font itself (skrifa's autohinter). Renamed as the Ubuntu Font Licence 2(c)
asks of a modified version that is not substantially changed.

    python3 web/unhint_font.py SOURCE.ttf OUT.ttf     (web/font.sh runs it with its pinned fontTools)
"""

import sys

from fontTools.ttLib import TTFont

source, out = sys.argv[1], sys.argv[2]
# The source's timestamp, not today's: the same input gives the same bytes.
font = TTFont(source, recalcTimestamp=False)
for table in ("fpgm", "prep", "cvt ", "hdmx", "VDMX", "LTSH"):
    if table in font:
        del font[table]
glyf = font["glyf"]
for name in font.getGlyphOrder():
    glyf[name].removeHinting()
maxp = font["maxp"]
for field in ("maxTwilightPoints", "maxStorage", "maxFunctionDefs", "maxInstructionDefs",
              "maxStackElements", "maxSizeOfInstructions"):
    setattr(maxp, field, 0)
maxp.maxZones = 1
# Smoothing at every size: what 'gasp' says for a font without hinting.
font["gasp"].gaspRange = {0xFFFF: 0x000A}
for record in font["name"].names:
    if record.nameID in (1, 3, 4, 16, 18, 21):
        record.string = str(record) + " derivative EmpowerNav"
    elif record.nameID == 6:
        record.string = str(record) + "-derivative-EmpowerNav"
font.save(out, reorderTables=True)
