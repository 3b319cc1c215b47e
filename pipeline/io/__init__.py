"""Files and codecs: the only part of the pipeline that reads or writes them."""
