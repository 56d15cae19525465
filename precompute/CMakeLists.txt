# ca_precompute: visibility, form factors, symbolic light exchange, parallel HDF5 output.
