# ca_viewer: GPU evaluation and rendering (arrives with the viewer issue).
