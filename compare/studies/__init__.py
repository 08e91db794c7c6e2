"""The paper's parametric studies (Figs 5-15) regenerated: what each runs (`compute`) and
its claims judged against the paper's numbers (`judge`); `compare.render.studies_page`
draws and words them."""
