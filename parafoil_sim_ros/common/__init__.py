"""What every layer shares, the model included: limits on the files and text users hand in, plain
values for standard readers, the config directory, and the command line every executable takes."""
