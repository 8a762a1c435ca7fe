"""lspbd: programming by demonstration with LS-SVM. This package holds the plotting module (`lspbd.plot`);
the C++ core is used through the `lspbd` command-line tool."""
