"""The steps put together: grey frames in, one record per frame out (the detector, its
detection overlapped in a thread of its own), and the agreement of two layers (the paper's
Jaccard, boundary offsets, episodes). Pure, as ``method``: no file, process, clock or sleep."""
