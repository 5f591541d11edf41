# Table 2 of Moshaiov & Tal as printed: P (% of the final population solving), M (median
# normalised time), B (best normalised time) per target task, for ESO and EMO ancestry.
# null: the paper's empty cells (ESO on T5: nothing solved). The paper reports no random row.
ESO:
  P: [15, 7, 16, 14, 0, 22]
  M: [1, 1, 1, 1, null, 1]
  B: [0.48, 0.30, 0.20, 0.60, null, 0.26]
EMO:
  P: [23, 40, 79, 58, 14.5, 60]
  M: [1, 1, 0.36, 0.40, 1, 0.39]
  B: [0.15, 0.14, 0.20, 0.38, 0.29, 0.25]
