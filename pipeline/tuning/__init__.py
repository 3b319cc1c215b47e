"""Tuning and the dataset report: FSSRS with its disk cache of stages (an edge: it reads
and writes files) and the paper's Table 4 for any dataset."""
